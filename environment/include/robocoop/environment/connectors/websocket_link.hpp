#pragma once
// What the rosbridge connector's WebSocket server and client share (DESIGN.md §10): limits,
// counters, the items a link hands to its owner, and ws:// URL parsing. The transport moves
// text frames; it knows nothing of JSON. Boost stays out of these headers: Beast and Asio live
// in src/ only.
#include <any>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace robocoop::environment::connectors {

// Server side: 1, 2, 3, ... in accept order, never reused by one server. Client side: always 0.
using ConnectionId = std::uint64_t;

struct LinkLimits {
  // A received message larger than this closes its connection (close code 1009), counted in
  // LinkStats::oversized.
  std::size_t max_frame_bytes = std::size_t{1} << 20;
  // Frames waiting to be written on one connection, and their bytes (the frame being written
  // aside). A frame that would exceed either drops the oldest waiting frames until it fits
  // (LinkStats::dropped_out, one each): a slow or stuck peer loses old state, never stalls
  // others, and holds a bounded amount of memory. The newest frame is always kept, even alone
  // over max_queue_bytes.
  std::size_t max_queue = 1024;
  std::size_t max_queue_bytes = std::size_t{8} << 20;
  // Received messages waiting for drain() from one connection, and their bytes (as received).
  // A message that would exceed either drops that connection's oldest waiting messages until it
  // fits (LinkStats::dropped_in, one each), so a flooding peer loses its own frames, never
  // another's; the newest is always kept. At most max_connections connections (a client: one)
  // have messages waiting: past that, a closed connection whose messages were not drained yet
  // loses them, the oldest first. Opened and closed events are never dropped.
  std::size_t max_inbound = 4096;
  std::size_t max_inbound_bytes = std::size_t{16} << 20;
  // Server only: connections open or opening at once; one more is closed at once on accept
  // (LinkStats::refused).
  std::size_t max_connections = 64;
  // Seconds allowed for the TCP connect (client), the opening handshake and the closing
  // handshake; a peer that connects and says nothing is dropped after this.
  double handshake_timeout = 5.0;
  // Seconds without receiving anything after which a ping is sent (at half of it) and then the
  // connection is closed: finds dead, half-open and never-reading peers. 0 = never.
  double idle_timeout = 20.0;
};

// A snapshot of a link's counters (each counter is atomic inside the link).
struct LinkStats {
  std::uint64_t frames_in = 0;           // text messages received (including those dropped_in)
  std::uint64_t frames_out = 0;          // text messages written to a socket
  std::uint64_t bytes_in = 0;            // payload bytes of frames_in
  std::uint64_t bytes_out = 0;           // payload bytes of frames_out
  std::uint64_t dropped_out = 0;         // outbound queue full: the oldest waiting frame dropped
  std::uint64_t dropped_offline = 0;     // sent with no open connection, or still queued at close
  std::uint64_t dropped_in = 0;          // inbound queue full: the oldest received frame dropped
  std::uint64_t oversized = 0;           // received message over max_frame_bytes (conn. closed)
  std::uint64_t binary_frames = 0;       // received binary messages (dropped; we speak JSON text)
  std::uint64_t connections_opened = 0;  // WebSocket handshakes completed
  std::uint64_t connections_closed = 0;  // opened connections that ended, for any reason
  std::uint64_t refused = 0;             // server: accepted over max_connections, closed at once
  std::uint64_t handshake_failures = 0;  // server: TCP peers that never completed a handshake
  std::uint64_t connect_failures = 0;    // client: attempts that failed before opening
  std::uint64_t reconnects = 0;          // client: connections opened after the first one
  std::uint64_t hook_errors = 0;         // the frame hook threw (the message queued as received)
};

// One item handed to the owner by drain().
struct Incoming {
  enum class Kind { message, opened, closed };
  ConnectionId connection = 0;
  Kind kind = Kind::message;
  // message: the text frame. opened: the peer ("127.0.0.1:40312" on a server, the URL on a
  // client). closed: why, for logs ("eof", "closed by peer (1000)", "oversized frame", ...).
  // A frame hook may have cleared a message's text.
  std::string text;
  // message: what the frame hook made of it, if anything. Empty without a hook, when the hook
  // threw, and for messages queued before the hook was set; always empty for events.
  std::any decoded;
};

// Called by a link's io thread on every received text message before it is queued for drain():
// the protocol layer's chance to parse off the owner's thread. It may fill `decoded` and clear
// `text`; `connection` and `kind` are the link's (changes to them are undone). It must not
// block, and must not call into the link. If it throws, the exception is counted
// (LinkStats::hook_errors) and the message is queued as received, with `decoded` empty.
using FrameHook = std::function<void(Incoming&)>;

// A text frame's payload shared, immutable, between the queues of the connections sending it.
using SharedText = std::shared_ptr<const std::string>;

struct WsUrl {
  std::string host;  // name or address; an IPv6 address without its brackets
  std::uint16_t port = 80;
  std::string path = "/";  // path and query, starts with '/'
};

// ws://host[:port][/path][?query] (scheme case-insensitive; host a name, an IPv4 address or a
// bracketed IPv6 address; port 1..65535, default 80; path default "/"). Rejects other schemes
// (wss: no TLS here), user info, fragments, spaces and control characters.
std::optional<WsUrl> parse_ws_url(std::string_view url);

// The Host header value for `url`: host:port, IPv6 in brackets.
std::string host_header(const WsUrl& url);

// ----------------------------------------------------------------------------------------------
// Implementation details shared by the server and the client; not for the protocol layer.
namespace detail {

struct AtomicStats {
  std::atomic<std::uint64_t> frames_in{0}, frames_out{0}, bytes_in{0}, bytes_out{0}, dropped_out{0},
      dropped_offline{0}, dropped_in{0}, oversized{0}, binary_frames{0}, connections_opened{0},
      connections_closed{0}, refused{0}, handshake_failures{0}, connect_failures{0}, reconnects{0},
      hook_errors{0};
  LinkStats snapshot() const;
};

inline void bump(std::atomic<std::uint64_t>& counter, std::uint64_t n = 1) {
  counter.fetch_add(n, std::memory_order_relaxed);
}

// Received items waiting for drain(), queued per connection and handed out in arrival order.
// Each connection holds at most `max_messages` messages and `max_bytes` bytes of them (and its
// newest message); at most `connections` connections hold messages. Events are never dropped,
// nor counted.
class Inbox {
 public:
  Inbox(std::size_t max_messages, std::size_t max_bytes, std::size_t connections);
  // `bytes`: what the item counts for: a message's size as received (a hook may have cleared
  // its text), an event's text size. Returns how many older messages were dropped to make
  // room: the same connection's oldest; or, when one more connection would hold messages than
  // allowed, all those of the connection whose messages are the oldest, closed ones first.
  std::size_t push(Incoming item, std::size_t bytes);
  // Items in arrival order, as many as fit in `max_bytes` (each counted as pushed; at least one).
  std::vector<Incoming> drain(std::size_t max_bytes = std::numeric_limits<std::size_t>::max());

 private:
  struct Entry {
    std::uint64_t seq;  // arrival order across connections
    std::size_t bytes;
    Incoming item;
  };
  struct Queue {
    std::deque<Entry> entries;
    std::size_t messages = 0;
    std::size_t bytes = 0;  // of its messages
  };
  static bool is_message(const Entry& entry);
  bool drop_oldest(Queue& queue);
  std::size_t evict_one_connection();

  std::mutex mutex_;
  std::map<ConnectionId, Queue> queues_;  // empty ones are erased by drain()
  std::uint64_t next_seq_ = 0;
  std::size_t holding_ = 0;  // queues with messages
  const std::size_t max_messages_, max_bytes_, connections_;
};

using Frame = SharedText;

// One connection's outbound frames: filled by any thread, emptied by the io thread one write
// at a time; at most `max_pending` frames and `max_bytes` bytes wait, pinned ones included.
// Pinned frames (the client's greeting) are written first and never dropped.
class Outbox {
 public:
  Outbox(std::size_t max_pending, std::size_t max_bytes)
      : max_pending_(max_pending), max_bytes_(max_bytes) {}

  struct Pushed {
    bool accepted = false;    // false: not open (nothing queued)
    std::size_t dropped = 0;  // how many of the oldest waiting unpinned frames made room
    bool wake = false;        // true: the io thread must be told to write (post pump)
  };
  Pushed push(Frame frame);

  // io thread. Opens the outbox, with `pinned` first in line.
  void open(const std::vector<Frame>& pinned);
  // Any thread. Stops accepting new frames; what is queued is still written.
  void seal();
  // io thread. Closes; returns the number of waiting frames discarded.
  std::size_t close();
  // io thread. The next frame to write, or null when there is none, a write is in flight or
  // the outbox is closed. A non-null result marks a write in flight until done().
  Frame next();
  void done();
  // io thread. Sealed, nothing waiting and nothing in flight.
  bool drained();
  bool idle();  // nothing in flight

 private:
  enum class State { closed, open, sealed };
  struct Item {
    Frame frame;
    bool pinned;
  };
  std::mutex mutex_;
  std::deque<Item> items_;
  std::size_t bytes_ = 0;  // of items_
  const std::size_t max_pending_, max_bytes_;
  std::size_t pinned_ = 0;  // items_ starts with this many pinned frames
  State state_ = State::closed;
  bool writing_ = false;
  bool wake_pending_ = false;
};

}  // namespace detail
}  // namespace robocoop::environment::connectors
