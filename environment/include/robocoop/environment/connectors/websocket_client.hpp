#pragma once
// A WebSocket client moving text frames for the rosbridge v2 protocol (DESIGN.md §10): one
// robot's link to a rosbridge_server or to `robocoop serve-sim`. It owns one background io
// thread that connects, and reconnects with exponential back-off whenever the connection fails
// or drops; the owner never blocks on the network. All public members are thread-safe.
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "robocoop/environment/connectors/websocket_link.hpp"

namespace robocoop::environment::connectors {

// Seconds between connection attempts: `initial` after a drop or a first failure, times
// `factor` after each further failure, at most `max`; back to `initial` once a connection opens.
struct Backoff {
  double initial = 0.1;
  double max = 2.0;
  double factor = 2.0;
};

class WebSocketClient {
 public:
  // url: ws://host[:port][/path] (see parse_ws_url). Starts connecting at once, in the
  // background. `greeting`: as set_greeting(), in place before the first attempt. Throws
  // std::invalid_argument naming the URL when it is not a ws:// URL (wss:// is not supported),
  // or on nonsensical limits or back-off.
  explicit WebSocketClient(std::string url, LinkLimits limits = {}, Backoff backoff = {},
                           std::vector<std::string> greeting = {});
  ~WebSocketClient();  // stop()
  WebSocketClient(const WebSocketClient&) = delete;
  WebSocketClient& operator=(const WebSocketClient&) = delete;

  const WsUrl& url() const;
  bool connected() const;

  // Frames written first, in this order, on every connection (the first and each reconnection),
  // before anything send() queues on it: the protocol layer's advertise/subscribe ops, so they
  // survive reconnects. Replacing it takes effect at the next connection; it sends nothing on
  // the current one (send() new ops yourself too). Greeting frames are never dropped for room.
  void set_greeting(std::vector<std::string> frames);

  // Queues a text frame on the current connection; never blocks. While disconnected the frame
  // is dropped (dropped_offline) and returns false: stale state is never replayed later. Frames
  // still queued when a connection drops are dropped too. A full queue (max_queue frames or
  // max_queue_bytes) drops its oldest waiting frames (dropped_out).
  bool send(std::string text);

  // Frames received and connection events since the previous call, in arrival order; each
  // connection is an opened event (text = the URL), its frames, then a closed event (text =
  // why). Connection id is 0.
  // `max_bytes`: at most this much text (at least one item), the rest left for the next call,
  // so that a flood cannot hold the owner's loop for long. A message counts for its size as
  // received, whatever the frame hook did to its text.
  std::vector<Incoming> drain(std::size_t max_bytes = std::numeric_limits<std::size_t>::max());

  // Sets (or, empty, removes) the hook the io thread runs on every received message before
  // queuing it (see FrameHook), on every connection. It must not block, nor call into the
  // client. Messages queued before it is set are not run through it, so the owner still handles
  // messages with `decoded` empty. Waits for a call of the previous hook in progress to end;
  // that one is not called again.
  void set_frame_hook(FrameHook hook);

  LinkStats stats() const;

  // Closes the connection (close handshake 1001 if the server keeps up, cut otherwise, at most
  // ~50 ms), stops reconnecting and joins the io thread. Idempotent.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace robocoop::environment::connectors
