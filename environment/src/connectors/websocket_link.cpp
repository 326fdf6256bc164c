#include "robocoop/environment/connectors/websocket_link.hpp"

#include <algorithm>
#include <cctype>

namespace robocoop::environment::connectors {
namespace {

bool is_host_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '-' || c == '.' || c == '_';
}

bool is_ipv6_char(char c) {
  return std::isxdigit(static_cast<unsigned char>(c)) != 0 || c == ':' || c == '.';
}

std::optional<std::uint16_t> parse_port(std::string_view text) {
  if (text.empty() || text.size() > 5) return std::nullopt;
  unsigned value = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    value = value * 10 + static_cast<unsigned>(c - '0');
  }
  if (value < 1 || value > 65535) return std::nullopt;
  return static_cast<std::uint16_t>(value);
}

}  // namespace

std::optional<WsUrl> parse_ws_url(std::string_view url) {
  constexpr std::string_view scheme = "ws://";
  if (url.size() <= scheme.size()) return std::nullopt;
  for (std::size_t i = 0; i < scheme.size(); ++i)
    if (std::tolower(static_cast<unsigned char>(url[i])) != scheme[i]) return std::nullopt;
  for (char c : url) {
    const auto u = static_cast<unsigned char>(c);
    if (u <= 0x20 || u == 0x7f || c == '#') return std::nullopt;
  }
  const std::string_view rest = url.substr(scheme.size());
  const std::size_t end_authority = rest.find_first_of("/?");
  const std::string_view authority = rest.substr(0, end_authority);
  WsUrl out;
  if (end_authority != std::string_view::npos) {
    const std::string_view tail = rest.substr(end_authority);
    // Appended rather than "/" + std::string(tail): GCC 12 warns wrongly on that (-Wrestrict,
    // GCC bug 105329).
    out.path = tail.front() == '?' ? std::string("/") : std::string();
    out.path += tail;
  }
  if (authority.empty() || authority.find('@') != std::string_view::npos) return std::nullopt;

  std::string_view host;
  std::string_view port_text;
  bool has_port = false;
  if (authority.front() == '[') {
    const std::size_t close = authority.find(']');
    if (close == std::string_view::npos) return std::nullopt;
    host = authority.substr(1, close - 1);
    if (host.empty() || host.find(':') == std::string_view::npos ||
        !std::all_of(host.begin(), host.end(), is_ipv6_char))
      return std::nullopt;
    const std::string_view after = authority.substr(close + 1);
    if (!after.empty()) {
      if (after.front() != ':') return std::nullopt;
      has_port = true;
      port_text = after.substr(1);
    }
  } else {
    const std::size_t colon = authority.find(':');
    host = authority.substr(0, colon);
    if (colon != std::string_view::npos) {
      has_port = true;
      port_text = authority.substr(colon + 1);
    }
    if (host.empty() || !std::all_of(host.begin(), host.end(), is_host_char)) return std::nullopt;
  }
  if (has_port) {
    const auto port = parse_port(port_text);
    if (!port) return std::nullopt;
    out.port = *port;
  }
  out.host = std::string(host);
  return out;
}

std::string host_header(const WsUrl& url) {
  const bool ipv6 = url.host.find(':') != std::string::npos;
  return (ipv6 ? "[" + url.host + "]" : url.host) + ":" + std::to_string(url.port);
}

namespace detail {

LinkStats AtomicStats::snapshot() const {
  constexpr auto relaxed = std::memory_order_relaxed;
  LinkStats s;
  s.frames_in = frames_in.load(relaxed);
  s.frames_out = frames_out.load(relaxed);
  s.bytes_in = bytes_in.load(relaxed);
  s.bytes_out = bytes_out.load(relaxed);
  s.dropped_out = dropped_out.load(relaxed);
  s.dropped_offline = dropped_offline.load(relaxed);
  s.dropped_in = dropped_in.load(relaxed);
  s.oversized = oversized.load(relaxed);
  s.binary_frames = binary_frames.load(relaxed);
  s.connections_opened = connections_opened.load(relaxed);
  s.connections_closed = connections_closed.load(relaxed);
  s.refused = refused.load(relaxed);
  s.handshake_failures = handshake_failures.load(relaxed);
  s.connect_failures = connect_failures.load(relaxed);
  s.reconnects = reconnects.load(relaxed);
  s.hook_errors = hook_errors.load(relaxed);
  return s;
}

bool Inbox::is_message(const Entry& entry) {
  return entry.item.kind == Incoming::Kind::message;
}

Inbox::Inbox(std::size_t max_messages, std::size_t max_bytes, std::size_t connections)
    : max_messages_(max_messages), max_bytes_(max_bytes), connections_(connections) {}

std::size_t Inbox::push(Incoming item, std::size_t bytes) {
  std::lock_guard lock(mutex_);
  Queue& queue = queues_[item.connection];
  std::size_t dropped = 0;
  if (item.kind == Incoming::Kind::message) {
    while ((queue.messages >= max_messages_ || queue.bytes + bytes > max_bytes_) &&
           drop_oldest(queue))
      ++dropped;
    // Only connections that closed before the owner drained them can push this over (live
    // ones are at most max_connections): what they left goes, never a live one's.
    if (queue.messages == 0 && holding_ >= connections_) dropped += evict_one_connection();
    if (queue.messages++ == 0) ++holding_;
    queue.bytes += bytes;
  }
  queue.entries.push_back({next_seq_++, bytes, std::move(item)});
  return dropped;
}

bool Inbox::drop_oldest(Queue& queue) {
  // Only events, and few of them, come before a queue's oldest message.
  const auto oldest = std::find_if(queue.entries.begin(), queue.entries.end(), is_message);
  if (oldest == queue.entries.end()) return false;
  queue.bytes -= oldest->bytes;
  if (--queue.messages == 0) --holding_;
  queue.entries.erase(oldest);
  return true;
}

std::size_t Inbox::evict_one_connection() {
  // A closed queue ends with its closed event; among those (else among all), the one whose
  // oldest message arrived first.
  Queue* victim = nullptr;
  bool victim_closed = false;
  std::uint64_t victim_seq = 0;
  for (auto& [id, queue] : queues_) {
    if (queue.messages == 0) continue;
    const bool closed = queue.entries.back().item.kind == Incoming::Kind::closed;
    const auto oldest = std::find_if(queue.entries.begin(), queue.entries.end(), is_message);
    if (!victim || (closed && !victim_closed) ||
        (closed == victim_closed && oldest->seq < victim_seq)) {
      victim = &queue;
      victim_closed = closed;
      victim_seq = oldest->seq;
    }
  }
  std::size_t dropped = 0;
  while (victim && drop_oldest(*victim)) ++dropped;
  return dropped;
}

std::vector<Incoming> Inbox::drain(std::size_t max_bytes) {
  std::vector<Incoming> taken;
  std::lock_guard lock(mutex_);
  std::size_t bytes = 0;
  for (bool full = false; !full;) {
    // The queue holding the earliest item, and when the earliest of the others arrived: the
    // items before that are next in arrival order, taken in one run.
    Queue* first = nullptr;
    std::uint64_t others = std::numeric_limits<std::uint64_t>::max();
    for (auto& [id, queue] : queues_) {
      if (queue.entries.empty()) continue;
      const std::uint64_t seq = queue.entries.front().seq;
      if (first && seq > first->entries.front().seq) {
        others = std::min(others, seq);
        continue;
      }
      if (first) others = first->entries.front().seq;
      first = &queue;
    }
    if (!first) break;
    while (!first->entries.empty() && first->entries.front().seq < others) {
      Entry& entry = first->entries.front();
      if (!taken.empty() && bytes + entry.bytes > max_bytes) {
        full = true;
        break;
      }
      bytes += entry.bytes;
      if (entry.item.kind == Incoming::Kind::message) {
        first->bytes -= entry.bytes;
        if (--first->messages == 0) --holding_;
      }
      taken.push_back(std::move(entry.item));
      first->entries.pop_front();
    }
  }
  std::erase_if(queues_, [](const auto& entry) { return entry.second.entries.empty(); });
  return taken;
}

Outbox::Pushed Outbox::push(Frame frame) {
  std::lock_guard lock(mutex_);
  Pushed result;
  if (state_ != State::open) return result;
  result.accepted = true;
  bytes_ += frame->size();
  items_.push_back({std::move(frame), false});
  // Pinned frames are a prefix of the queue; the oldest unpinned one follows them. The last,
  // the newest, stays.
  while ((items_.size() > max_pending_ || bytes_ > max_bytes_) && items_.size() > pinned_ + 1) {
    const auto oldest = items_.begin() + static_cast<std::ptrdiff_t>(pinned_);
    bytes_ -= oldest->frame->size();
    items_.erase(oldest);
    ++result.dropped;
  }
  if (!writing_ && !wake_pending_) {
    wake_pending_ = true;
    result.wake = true;
  }
  return result;
}

void Outbox::open(const std::vector<Frame>& pinned) {
  std::lock_guard lock(mutex_);
  items_.clear();
  bytes_ = 0;
  for (const Frame& frame : pinned) {
    items_.push_back({frame, true});
    bytes_ += frame->size();
  }
  pinned_ = items_.size();
  state_ = State::open;
  writing_ = false;
  wake_pending_ = false;
}

void Outbox::seal() {
  std::lock_guard lock(mutex_);
  if (state_ == State::open) state_ = State::sealed;
}

std::size_t Outbox::close() {
  std::lock_guard lock(mutex_);
  const std::size_t discarded = items_.size();
  items_.clear();
  bytes_ = 0;
  pinned_ = 0;
  state_ = State::closed;
  return discarded;
}

Frame Outbox::next() {
  std::lock_guard lock(mutex_);
  wake_pending_ = false;
  if (state_ == State::closed || writing_ || items_.empty()) return nullptr;
  Frame frame = std::move(items_.front().frame);
  bytes_ -= frame->size();
  if (items_.front().pinned) --pinned_;
  items_.pop_front();
  writing_ = true;
  return frame;
}

void Outbox::done() {
  std::lock_guard lock(mutex_);
  writing_ = false;
}

bool Outbox::drained() {
  std::lock_guard lock(mutex_);
  return state_ == State::sealed && !writing_ && items_.empty();
}

bool Outbox::idle() {
  std::lock_guard lock(mutex_);
  return !writing_;
}

}  // namespace detail
}  // namespace robocoop::environment::connectors
