// The rosbridge v2 server side of serve-sim; see the header. Semantics follow the protocol
// spec (ROSBRIDGE_PROTOCOL.md, RobotWebTools/rosbridge_suite: §3.2.1-§3.2.5 of the ros2 branch
// for topic ops; status and set_level are §3.2 "Status messages" of the ros1 branch, dropped
// from the newer text but still what rosbridge_server sends) and, where the spec is silent,
// rosbridge_library itself (subscription_modifiers.py for throttle_rate and queue_length).
#include "robocoop/environment/connectors/rosbridge_broker.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <deque>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>
#include <variant>

#include "robocoop/environment/connectors/frame_decoding.hpp"
#include "robocoop/environment/connectors/rosbridge_protocol.hpp"
#include "robocoop/environment/connectors/websocket_server.hpp"

namespace robocoop::environment::connectors {

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string dump(const json& j) {
  // `replace`: never throw on a string holding invalid UTF-8.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

// The frame every subscriber of `topic` receives, so one text serves them all; built by hand so
// the msg is not copied into a Publish first. No id: rosbridge's outgoing publishes carry none.
std::string publish_text(std::string_view topic, const json& msg) {
  std::string out = R"({"op":"publish","topic":)";
  out += dump(json(std::string(topic)));
  out += R"(,"msg":)";
  out += dump(msg);
  out += '}';
  return out;
}

// Peer-supplied text (an op or topic name) made short and ASCII for a status message.
std::string printable(std::string_view s, std::size_t max = 80) {
  std::string out;
  for (const char c : s) {
    if (out.size() == max) return out + "...";
    out += (c >= 0x20 && c <= 0x7e) ? c : '?';
  }
  return out;
}

// Status levels (ros1 spec §3.2): a connection is sent the status messages at or below its
// level; rosbridge's default is "error".
enum class Level { none = 0, error = 1, warning = 2, info = 3 };

const char* level_name(Level level) {
  switch (level) {
    case Level::error:
      return "error";
    case Level::warning:
      return "warning";
    case Level::info:
      return "info";
    case Level::none:
      break;
  }
  return "none";
}

// Ops of the rosbridge v2 protocol (both spec versions) that this broker does not serve: a
// well-formed one is answered and counted, but is no sign of a broken peer.
bool known_unsupported_op(std::string_view op) {
  // Transformation, authentication and status ops, then services (service_request is the
  // ros1 spec's) and actions.
  static constexpr std::string_view kOps[] = {"fragment",
                                              "png",
                                              "auth",
                                              "status",
                                              "advertise_service",
                                              "unadvertise_service",
                                              "call_service",
                                              "service_response",
                                              "service_request",
                                              "advertise_action",
                                              "unadvertise_action",
                                              "send_action_goal",
                                              "cancel_action_goal",
                                              "action_feedback",
                                              "action_result"};
  return std::find(std::begin(kOps), std::end(kOps), op) != std::end(kOps);
}

// The id of a frame that failed to decode, so its status error can carry it (spec §1). Only
// worth a second parse when the JSON itself was fine (a field had the wrong type).
// A second parse runs on the owner's thread (the first ran on the io thread): only for frames
// small enough to parse in a fraction of a millisecond; a big one gets its error without an id.
constexpr std::size_t kMaxReparseBytes = 16 * 1024;

std::optional<std::string> salvage_id(std::string_view text, const std::string& reason) {
  if (reason.starts_with("malformed JSON") || reason.starts_with("JSON text of") ||
      text.size() > kMaxReparseBytes) {
    return std::nullopt;
  }
  const Decoded<json> parsed = parse_json(text);
  const json* root = std::get_if<json>(&parsed);
  if (root == nullptr || !root->is_object()) return std::nullopt;
  const auto id = root->find("id");
  if (id == root->end()) return std::nullopt;
  if (id->is_string()) return printable(id->get_ref<const std::string&>(), 200);
  if (id->is_number_unsigned()) return std::to_string(id->get<std::uint64_t>());
  if (id->is_number_integer()) return std::to_string(id->get<std::int64_t>());
  return std::nullopt;
}

std::string normalised(std::string_view type) {
  return ros_type(type, RosVersion::ros1);
}

}  // namespace

struct RosbridgeBroker::Impl {
  // One subscription id of a connection on a topic (spec §3.2.4).
  struct Params {
    std::int64_t throttle_ms = 0;
    std::size_t queue_length = 0;
    bool typed = false;  // holds a reference on the topic's type
  };

  // A message held back by throttle_rate.
  struct Held {
    SharedText text;
    std::uint64_t seq = 0;  // arrival order over the broker: the connection budget drops oldest
  };

  // A connection's subscription to a topic: its ids merged as the spec says ("the lowest
  // throttle_rate ... and highest queue_length").
  struct Subscription {
    std::map<std::string, Params> ids;  // "" for no id, "#" + id otherwise
    std::int64_t throttle_ms = 0;
    std::size_t queue_length = 0;
    std::optional<Clock::time_point> last_sent;
    std::deque<Held> pending;  // at most queue_length, and the byte budgets
    std::size_t pending_bytes = 0;
  };

  // A client message waiting for take().
  struct Received {
    json msg;
    std::size_t bytes = 0;  // its frame's text
  };

  struct Topic {
    std::string type;  // ROS 1 spelling; empty when unknown
    bool local_typed = false;
    bool local_advertised = false;
    bool listened = false;
    bool reserved = false;      // Publishers::local_only
    std::size_t type_refs = 0;  // client declarations holding `type` (advertise, typed subscribe)
    std::size_t advertisers = 0;
    std::map<ConnectionId, Subscription> subscriptions;
    std::deque<Received> inbox;  // client messages for take(), when listened
    std::size_t inbox_bytes = 0;
  };

  struct Connection {
    std::string peer;
    std::uint64_t bad_frames = 0;
    std::uint64_t bad_in_a_row = 0;
    std::uint64_t unsupported = 0;
    Level level = Level::error;
    bool closing = false;  // close() requested: ignore what it still sends
    std::set<std::string, std::less<>> subscribed;
    std::set<std::string, std::less<>> advertised;
    std::size_t pending_bytes = 0;  // over all its subscriptions
  };

  using Topics = std::map<std::string, Topic, std::less<>>;

  WebSocketServer server;
  BrokerLimits limits;
  Topics topics;
  std::map<ConnectionId, Connection> conns;
  // Subscriptions with pending messages, visited by poll(); empty when idle. Ordered by
  // connection, so that one connection's are found together for its byte budget. A
  // subscription leaves it before it is erased (remove_subscription), so the pointer holds.
  std::map<std::pair<ConnectionId, std::string>, Subscription*> waiting;
  std::uint64_t next_seq = 0;
  std::size_t pending_total = 0;  // bytes, over every subscription
  std::size_t local_total = 0;    // bytes, over every inbox
  BrokerStats counters;

  Impl(std::string host, std::uint16_t port, LinkLimits link, BrokerLimits broker)
      : server(std::move(host), port, link), limits(broker) {
    // Frames are parsed on the server's io thread, not the simulation's (frame_decoding.hpp).
    server.set_frame_hook(decode_frames_on_arrival(true));  // ids and set_level read the text
  }

  // --- Types ---------------------------------------------------------------------------------

  // Registers a client declaration of `type` (normalised); false on a mismatch (spec §3.2.1:
  // "an error status message is sent and this message is dropped").
  static bool hold_type(Topic& t, const std::string& type) {
    if (!t.type.empty() && t.type != type) return false;
    t.type = type;
    ++t.type_refs;
    return true;
  }
  static void release_type(Topic& t) {
    if (t.type_refs > 0) --t.type_refs;
    if (t.type_refs == 0 && !t.local_typed) t.type.clear();
  }
  void erase_if_unused(Topics::iterator it) {
    const Topic& t = it->second;
    if (!t.local_advertised && !t.listened && t.subscriptions.empty() && t.advertisers == 0) {
      topics.erase(it);
    }
  }
  Topic& declare_local(std::string_view topic, std::string_view type) {
    Topic& t = topics.try_emplace(std::string(topic)).first->second;
    std::string n = normalised(type);
    if (n.empty())
      throw std::invalid_argument("rosbridge broker: empty type for " + printable(topic));
    if (t.local_typed && t.type != n) {
      throw std::invalid_argument("rosbridge broker: topic " + printable(topic) + " declared as " +
                                  t.type + " and as " + n);
    }
    t.type = std::move(n);
    t.local_typed = true;
    return t;
  }

  // --- Sending -------------------------------------------------------------------------------

  void status(ConnectionId id, const Connection& c, Level level, std::string_view msg,
              const std::optional<std::string>& op_id) {
    if (level > c.level) return;
    json j{{"op", "status"}, {"level", level_name(level)}, {"msg", std::string(msg)}};
    if (op_id) j["id"] = *op_id;
    server.send(id, dump(j));
    ++counters.status_sent;
  }

  void send_publish(ConnectionId id, Subscription& s, SharedText text, Clock::time_point now) {
    server.send(id, std::move(text));
    s.last_sent = now;
    ++counters.delivered;
  }

  static bool due(const Subscription& s, Clock::time_point now) {
    return s.throttle_ms == 0 || !s.last_sent ||
           now - *s.last_sent >= std::chrono::milliseconds(s.throttle_ms);
  }

  // Takes a subscription's oldest pending message off, and its bytes off the counts.
  SharedText pop_pending(ConnectionId id, Subscription& s) {
    SharedText text = std::move(s.pending.front().text);
    s.pending.pop_front();
    const std::size_t n = text->size();
    s.pending_bytes -= n;
    pending_total -= n;
    const auto c = conns.find(id);
    if (c != conns.end()) c->second.pending_bytes -= n;
    return text;
  }

  // Queues `text` on a subscription and enforces the byte budgets (BrokerLimits): the oldest
  // pending go first, the message just queued never.
  void hold(const std::string& topic, ConnectionId id, Subscription& s, const SharedText& text) {
    const std::size_t n = text->size();
    s.pending.push_back({text, next_seq++});
    s.pending_bytes += n;
    pending_total += n;
    waiting.emplace(std::pair(id, topic), &s);
    while (s.pending_bytes > limits.max_pending_bytes_per_subscription && s.pending.size() > 1) {
      pop_pending(id, s);
      ++counters.dropped_by_budget;
    }
    const auto c = conns.find(id);
    if (c == conns.end()) return;
    c->second.pending_bytes += n;
    while (c->second.pending_bytes > limits.max_pending_bytes_per_connection) {
      // The connection's oldest pending message: the oldest front of its waiting subscriptions.
      // At most max_topics_per_connection of them, and only visited once over budget.
      auto oldest = waiting.end();
      for (auto w = waiting.lower_bound(std::pair(id, std::string()));
           w != waiting.end() && w->first.first == id; ++w) {
        const Subscription& o = *w->second;
        if (o.pending.empty() || (&o == &s && o.pending.size() == 1)) continue;
        if (oldest == waiting.end() || o.pending.front().seq < oldest->second->pending.front().seq)
          oldest = w;
      }
      if (oldest == waiting.end()) break;  // only the message just queued is left
      pop_pending(id, *oldest->second);
      ++counters.dropped_by_budget;
      if (oldest->second->pending.empty()) waiting.erase(oldest);
    }
  }

  // One publish to one subscription, as rosbridge_library's subscription_modifiers.py does:
  // without queue_length, a message arriving sooner than throttle_rate after the last one sent
  // is dropped; with it, messages wait in a queue of that length (oldest dropped when full) and
  // leave it one per throttle_rate, from poll(). Every queue and link holds the same `text`.
  bool deliver(const std::string& topic, ConnectionId id, Subscription& s, const SharedText& text,
               Clock::time_point now) {
    if (s.queue_length == 0 || (s.pending.empty() && due(s, now))) {
      if (!due(s, now)) {
        ++counters.dropped_by_throttle;
        return false;
      }
      send_publish(id, s, text, now);
      return true;
    }
    if (s.pending.size() >= s.queue_length) {
      pop_pending(id, s);
      ++counters.dropped_by_throttle;
    }
    hold(topic, id, s, text);
    return true;
  }

  // Sends `text` (a publish frame) to the topic's subscribers: one copy for them all.
  std::size_t fan_out(Topics::iterator it, std::string text, Clock::time_point now) {
    const SharedText shared = std::make_shared<const std::string>(std::move(text));
    ++counters.encoded;
    counters.encoded_bytes += shared->size();
    std::size_t n = 0;
    for (auto& [id, s] : it->second.subscriptions) {
      n += deliver(it->first, id, s, shared, now) ? 1 : 0;
    }
    return n;
  }

  void flush(Clock::time_point now) {
    for (auto w = waiting.begin(); w != waiting.end();) {
      Subscription& s = *w->second;
      const ConnectionId id = w->first.first;
      if (!s.pending.empty() && due(s, now)) send_publish(id, s, pop_pending(id, s), now);
      if (s.pending.empty()) {
        w = waiting.erase(w);
      } else {
        ++w;
      }
    }
  }

  // Merges a subscription's ids (spec §3.2.4) and trims its queue to the new length.
  void recompute(ConnectionId id, const std::string& topic, Subscription& s) {
    s.throttle_ms = std::numeric_limits<std::int64_t>::max();
    s.queue_length = 0;
    for (const auto& entry : s.ids) {
      s.throttle_ms = std::min(s.throttle_ms, entry.second.throttle_ms);
      s.queue_length = std::max(s.queue_length, entry.second.queue_length);
    }
    if (s.ids.empty()) s.throttle_ms = 0;
    while (s.pending.size() > s.queue_length) {
      pop_pending(id, s);
      ++counters.dropped_by_throttle;
    }
    if (s.pending.empty()) waiting.erase(std::pair(id, topic));
  }

  // A client message on a listened topic, kept for take() within the local queue's limits.
  void queue_local(Topic& t, json msg, std::size_t bytes) {
    if (t.inbox.size() >= limits.local_queue) drop_local(t);
    t.inbox.push_back({std::move(msg), bytes});
    t.inbox_bytes += bytes;
    local_total += bytes;
    ++counters.received_local;
    while (t.inbox_bytes > limits.max_local_queue_bytes && t.inbox.size() > 1) drop_local(t);
  }
  void drop_local(Topic& t) {
    t.inbox_bytes -= t.inbox.front().bytes;
    local_total -= t.inbox.front().bytes;
    t.inbox.pop_front();
    ++counters.dropped_local;
  }
  void clear_local(Topic& t) {
    local_total -= t.inbox_bytes;
    t.inbox_bytes = 0;
    t.inbox.clear();
  }

  // --- Connections ---------------------------------------------------------------------------

  void remove_subscription(Topics::iterator it, ConnectionId id) {
    const auto s = it->second.subscriptions.find(id);
    if (s == it->second.subscriptions.end()) return;
    for (const auto& entry : s->second.ids) {
      if (entry.second.typed) release_type(it->second);
    }
    pending_total -= s->second.pending_bytes;
    const auto c = conns.find(id);
    if (c != conns.end()) c->second.pending_bytes -= s->second.pending_bytes;
    waiting.erase(std::pair(id, it->first));
    it->second.subscriptions.erase(s);
  }

  // A closed connection leaves nothing behind (reconnect storms must not leak).
  void drop(ConnectionId id) {
    const auto c = conns.find(id);
    if (c == conns.end()) return;
    for (const std::string& topic : c->second.subscribed) {
      const auto it = topics.find(topic);
      if (it == topics.end()) continue;
      remove_subscription(it, id);
      erase_if_unused(it);
    }
    for (const std::string& topic : c->second.advertised) {
      const auto it = topics.find(topic);
      if (it == topics.end()) continue;
      if (it->second.advertisers > 0) --it->second.advertisers;
      release_type(it->second);
      erase_if_unused(it);
    }
    conns.erase(c);
  }

  void bad_frame(ConnectionId id, Connection& c, std::string_view reason,
                 const std::optional<std::string>& op_id) {
    ++c.bad_frames;
    ++c.bad_in_a_row;
    ++counters.bad_frames;
    status(id, c, Level::error, reason, op_id);
    if (c.bad_in_a_row > limits.max_bad_frames_in_a_row) {
      // The status above is queued first, so the peer learns why before the close handshake.
      server.close(id);
      c.closing = true;
      ++counters.closed_for_bad_frames;
    }
  }

  void refuse(ConnectionId id, Connection& c, std::string_view reason,
              const std::optional<std::string>& op_id) {
    ++counters.refused;
    status(id, c, Level::error, reason, op_id);
  }

  bool topic_too_long(ConnectionId id, Connection& c, const std::string& topic,
                      const std::optional<std::string>& op_id) {
    if (topic.size() <= limits.max_topic_bytes) return false;
    bad_frame(id, c,
              "topic of " + std::to_string(topic.size()) + " bytes is longer than the limit of " +
                  std::to_string(limits.max_topic_bytes),
              op_id);
    return true;
  }

  // A client may not publish on the local side's reserved topics (Publishers::local_only).
  bool refuse_reserved(ConnectionId id, Connection& c, std::string_view op, Topics::iterator it,
                       const std::optional<std::string>& op_id) {
    if (it == topics.end() || !it->second.reserved) return false;
    refuse(id, c,
           std::string(op) + " " + printable(it->first) +
               ": topic is published by this server only",
           op_id);
    return true;
  }

  bool topic_budget_spent(const Connection& c) const {
    return c.subscribed.size() + c.advertised.size() >= limits.max_topics_per_connection;
  }

  // --- Ops -----------------------------------------------------------------------------------

  void on_advertise(ConnectionId id, Connection& c, Advertise& a) {
    if (topic_too_long(id, c, a.topic, a.id)) return;
    c.bad_in_a_row = 0;
    const std::string type = normalised(a.type);
    auto it = topics.find(a.topic);
    if (refuse_reserved(id, c, "advertise", it, a.id)) return;
    if (c.advertised.contains(a.topic)) {
      // Already registered as a publisher (its type held): only the type is checked again.
      if (it != topics.end() && !it->second.type.empty() && it->second.type != type) {
        refuse(id, c,
               "advertise " + printable(a.topic) + ": topic has type " + it->second.type +
                   ", not " + printable(type),
               a.id);
      }
      return;
    }
    if (topic_budget_spent(c)) {
      refuse(id, c,
             "advertise " + printable(a.topic) + ": more than " +
                 std::to_string(limits.max_topics_per_connection) + " topics on one connection",
             a.id);
      return;
    }
    if (it == topics.end()) it = topics.try_emplace(a.topic).first;
    if (!hold_type(it->second, type)) {
      refuse(id, c,
             "advertise " + printable(a.topic) + ": topic has type " + it->second.type + ", not " +
                 printable(type),
             a.id);
      erase_if_unused(it);
      return;
    }
    ++it->second.advertisers;
    c.advertised.insert(a.topic);
  }

  void on_unadvertise(ConnectionId id, Connection& c, const Unadvertise& u) {
    c.bad_in_a_row = 0;
    const auto mine = c.advertised.find(u.topic);
    if (mine == c.advertised.end()) {
      // Spec §3.2.2: a warning, and the op is dropped.
      status(id, c, Level::warning,
             "unadvertise " + printable(u.topic) + ": not advertised by this client", u.id);
      return;
    }
    c.advertised.erase(mine);
    const auto it = topics.find(u.topic);
    if (it == topics.end()) return;
    if (it->second.advertisers > 0) --it->second.advertisers;
    release_type(it->second);
    erase_if_unused(it);
  }

  // Spec §3.2.3 drops a publish on a topic that does not exist; rosbridge_server itself
  // advertises it on the fly, and so does this broker, in effect: it is routed to whoever
  // listens (possibly nobody). The msg is not checked against the topic's type: the receiver
  // decodes it. `bytes`: the frame's text, what it counts in the local queue.
  void on_publish(ConnectionId id, Connection& c, Publish& p, std::size_t bytes,
                  Clock::time_point now) {
    if (topic_too_long(id, c, p.topic, p.id)) return;
    c.bad_in_a_row = 0;
    const auto it = topics.find(p.topic);
    if (refuse_reserved(id, c, "publish", it, p.id)) return;
    ++counters.routed;
    if (it == topics.end()) return;
    Topic& t = it->second;
    if (!t.subscriptions.empty()) fan_out(it, publish_text(p.topic, p.msg), now);
    if (t.listened) queue_local(t, std::move(p.msg), bytes);
  }

  void on_subscribe(ConnectionId id, Connection& c, Subscribe& s) {
    if (topic_too_long(id, c, s.topic, s.id)) return;
    c.bad_in_a_row = 0;
    const std::string what = "subscribe " + printable(s.topic) + ": ";
    if (s.compression && *s.compression != "none") {
      // Our frames are JSON text; a client asking for CBOR expects binary frames.
      refuse(id, c, what + "compression '" + printable(*s.compression) + "' is not supported",
             s.id);
      return;
    }
    std::optional<std::string> type;
    if (s.type) type = normalised(*s.type);
    auto it = topics.find(s.topic);
    const bool subscribed = c.subscribed.contains(s.topic);
    if (!subscribed && topic_budget_spent(c)) {
      refuse(id, c,
             what + "more than " + std::to_string(limits.max_topics_per_connection) +
                 " topics on one connection",
             s.id);
      return;
    }
    if (type && it != topics.end() && !it->second.type.empty() && it->second.type != *type) {
      refuse(id, c, what + "topic has type " + it->second.type + ", not " + printable(*type), s.id);
      return;
    }
    const std::string key = s.id ? "#" + *s.id : std::string();
    if (subscribed && it != topics.end()) {
      const auto sub = it->second.subscriptions.find(id);
      if (sub != it->second.subscriptions.end() && !sub->second.ids.contains(key) &&
          sub->second.ids.size() >= limits.max_subscription_ids) {
        refuse(id, c,
               what + "more than " + std::to_string(limits.max_subscription_ids) +
                   " subscription ids on one topic",
               s.id);
        return;
      }
    }
    if (it == topics.end()) it = topics.try_emplace(s.topic).first;
    Topic& t = it->second;
    Subscription& sub = t.subscriptions[id];
    Params params;
    params.throttle_ms = s.throttle_rate;
    params.queue_length = static_cast<std::size_t>(
        std::min<std::int64_t>(s.queue_length, static_cast<std::int64_t>(limits.max_queue_length)));
    params.typed = type.has_value() && hold_type(t, *type);  // cannot fail: checked above
    // Subscribing again under the same id replaces that subscription's parameters.
    const auto old = sub.ids.find(key);
    if (old != sub.ids.end()) {
      if (old->second.typed) release_type(t);
      old->second = params;
    } else {
      sub.ids.emplace(key, params);
    }
    recompute(id, it->first, sub);
    c.subscribed.insert(s.topic);
  }

  // Spec §3.2.5: with an id only that subscription ends, without one all of them.
  void on_unsubscribe(ConnectionId id, Connection& c, const Unsubscribe& u) {
    c.bad_in_a_row = 0;
    const auto it = topics.find(u.topic);
    if (it == topics.end()) return;
    const auto sub = it->second.subscriptions.find(id);
    if (sub == it->second.subscriptions.end()) return;
    if (u.id) {
      const auto entry = sub->second.ids.find("#" + *u.id);
      if (entry == sub->second.ids.end()) return;
      if (entry->second.typed) release_type(it->second);
      sub->second.ids.erase(entry);
      if (!sub->second.ids.empty()) {
        recompute(id, it->first, sub->second);
        return;
      }
    }
    remove_subscription(it, id);
    c.subscribed.erase(u.topic);
    erase_if_unused(it);
  }

  // ros1 spec §3.2.1: "If a bad string is specified, the message is dropped."
  void on_set_level(ConnectionId id, Connection& c, std::string_view text,
                    const std::optional<std::string>& op_id) {
    // A set_level op is a few dozen bytes; a big one is not parsed again here (a bad frame).
    const Decoded<json> parsed =
        text.size() <= kMaxReparseBytes ? parse_json(text) : Decoded<json>{DecodeError{"set_level frame too large"}};
    const json* root = std::get_if<json>(&parsed);
    const json* level = nullptr;
    if (root != nullptr && root->is_object()) {
      const auto f = root->find("level");
      if (f != root->end() && f->is_string()) level = &*f;
    }
    static constexpr std::array<std::pair<std::string_view, Level>, 4> kLevels = {
        {{"none", Level::none},
         {"error", Level::error},
         {"warning", Level::warning},
         {"info", Level::info}}};
    if (level != nullptr) {
      const std::string& name = level->get_ref<const std::string&>();
      for (const auto& [n, l] : kLevels) {
        if (name == n) {
          c.level = l;
          c.bad_in_a_row = 0;
          return;
        }
      }
    }
    bad_frame(id, c, "set_level: field 'level' must be one of none, error, warning, info", op_id);
  }

  void on_message(ConnectionId id, Incoming& in, Clock::time_point now) {
    const auto found = conns.find(id);
    if (found == conns.end() || found->second.closing) return;
    Connection& c = found->second;
    Frame frame = frame_of(in);
    const std::string_view text = in.text;
    if (auto* e = std::get_if<DecodeError>(&frame)) {
      bad_frame(id, c, e->reason, salvage_id(text, e->reason));
    } else if (auto* a = std::get_if<Advertise>(&frame)) {
      on_advertise(id, c, *a);
    } else if (auto* u = std::get_if<Unadvertise>(&frame)) {
      on_unadvertise(id, c, *u);
    } else if (auto* p = std::get_if<Publish>(&frame)) {
      on_publish(id, c, *p, text.size(), now);
    } else if (auto* s = std::get_if<Subscribe>(&frame)) {
      on_subscribe(id, c, *s);
    } else if (auto* us = std::get_if<Unsubscribe>(&frame)) {
      on_unsubscribe(id, c, *us);
    } else if (auto* op = std::get_if<UnsupportedOp>(&frame)) {
      if (op->op == "set_level") {
        on_set_level(id, c, text, op->id);
      } else if (known_unsupported_op(op->op)) {
        c.bad_in_a_row = 0;
        ++c.unsupported;
        ++counters.unsupported_ops;
        status(id, c, Level::error,
               "op '" + printable(op->op) + "' is not supported by this server (topics only)",
               op->id);
      } else {
        // Spec (ros1 §3.2): "Sending an incorrect opcode" is an error.
        bad_frame(id, c, "unknown op '" + printable(op->op) + "'", op->id);
      }
    }
  }
};

// ------------------------------------------------------------------------------ RosbridgeBroker

RosbridgeBroker::RosbridgeBroker(std::string host, std::uint16_t port, LinkLimits limits,
                                 BrokerLimits broker_limits) {
  if (broker_limits.local_queue == 0 || broker_limits.max_topics_per_connection == 0 ||
      broker_limits.max_subscription_ids == 0 || broker_limits.max_topic_bytes == 0) {
    throw std::invalid_argument(
        "rosbridge broker: local_queue, max_topics_per_connection, max_subscription_ids and "
        "max_topic_bytes must be positive");
  }
  impl_ = std::make_unique<Impl>(std::move(host), port, limits, broker_limits);
}

RosbridgeBroker::~RosbridgeBroker() = default;

std::uint16_t RosbridgeBroker::port() const {
  return impl_->server.port();
}

void RosbridgeBroker::advertise(std::string_view topic, std::string_view type,
                                Publishers publishers) {
  const bool reserve = publishers == Publishers::local_only;
  const auto it = impl_->topics.find(topic);
  if (reserve && it != impl_->topics.end() && it->second.listened) {
    throw std::invalid_argument("rosbridge broker: " + printable(topic) +
                                " is listened to: it cannot be reserved");
  }
  Impl::Topic& t = impl_->declare_local(topic, type);
  t.local_advertised = true;
  t.reserved = t.reserved || reserve;
}

std::size_t RosbridgeBroker::publish(std::string_view topic, const nlohmann::json& msg) {
  if (!msg.is_object()) {
    throw std::invalid_argument("rosbridge broker: publish on " + printable(topic) +
                                ": msg must be a JSON object");
  }
  ++impl_->counters.published;
  const auto it = impl_->topics.find(topic);
  if (it == impl_->topics.end() || it->second.subscriptions.empty()) return 0;
  return impl_->fan_out(it, publish_text(topic, msg), Clock::now());
}

void RosbridgeBroker::listen(std::string_view topic, std::string_view type) {
  const auto it = impl_->topics.find(topic);
  if (it != impl_->topics.end() && it->second.reserved) {
    throw std::invalid_argument("rosbridge broker: " + printable(topic) +
                                " is reserved: clients cannot publish on it");
  }
  impl_->declare_local(topic, type).listened = true;
}

std::vector<nlohmann::json> RosbridgeBroker::take(std::string_view topic) {
  const auto it = impl_->topics.find(topic);
  if (it == impl_->topics.end() || it->second.inbox.empty()) return {};
  std::vector<json> out;
  out.reserve(it->second.inbox.size());
  for (Impl::Received& r : it->second.inbox) out.push_back(std::move(r.msg));
  impl_->clear_local(it->second);
  return out;
}

std::optional<nlohmann::json> RosbridgeBroker::take_latest(std::string_view topic) {
  const auto it = impl_->topics.find(topic);
  if (it == impl_->topics.end() || it->second.inbox.empty()) return std::nullopt;
  json latest = std::move(it->second.inbox.back().msg);
  impl_->clear_local(it->second);
  return latest;
}

void RosbridgeBroker::poll() {
  // A bounded share per call (the rest waits for the next), so that a flood cannot hold the
  // simulation's loop.
  std::vector<Incoming> items = impl_->server.drain(std::size_t{1} << 20);
  if (items.empty() && impl_->waiting.empty()) return;  // idle: no clock read, no work
  const Clock::time_point now = Clock::now();
  for (Incoming& item : items) {
    switch (item.kind) {
      case Incoming::Kind::opened:
        impl_->conns[item.connection].peer = std::move(item.text);
        break;
      case Incoming::Kind::closed:
        impl_->drop(item.connection);
        break;
      case Incoming::Kind::message:
        impl_->on_message(item.connection, item, now);
        break;
    }
  }
  impl_->flush(now);
}

std::size_t RosbridgeBroker::subscribers(std::string_view topic) const {
  const auto it = impl_->topics.find(topic);
  return it == impl_->topics.end() ? 0 : it->second.subscriptions.size();
}

std::size_t RosbridgeBroker::topic_count() const {
  return impl_->topics.size();
}

std::string RosbridgeBroker::topic_type(std::string_view topic) const {
  const auto it = impl_->topics.find(topic);
  return it == impl_->topics.end() ? std::string() : it->second.type;
}

BrokerStats RosbridgeBroker::stats() const {
  BrokerStats out = impl_->counters;
  out.connections = impl_->conns.size();
  out.pending_bytes = impl_->pending_total;
  out.local_bytes = impl_->local_total;
  out.link = impl_->server.stats();
  return out;
}

std::vector<BrokerConnectionStats> RosbridgeBroker::connections() const {
  std::vector<BrokerConnectionStats> out;
  out.reserve(impl_->conns.size());
  for (const auto& [id, c] : impl_->conns) {
    out.push_back({id, c.peer, c.bad_frames, c.bad_in_a_row, c.unsupported, c.subscribed.size(),
                   c.advertised.size(), c.pending_bytes});
  }
  return out;
}

}  // namespace robocoop::environment::connectors
