#pragma once
// A WebSocket server moving text frames for the rosbridge v2 protocol (DESIGN.md §10): what
// `robocoop serve-sim` listens with. It owns one background io thread; the owner never blocks
// on the network: it polls drain() and queues with send()/broadcast(). All public members are
// thread-safe.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "robocoop/environment/connectors/websocket_link.hpp"

namespace robocoop::environment::connectors {

class WebSocketServer {
 public:
  // Listens on host:port (host an IP address, or "localhost"; port 0 = an ephemeral port) and
  // starts accepting. Throws std::runtime_error naming host:port when it cannot listen (port in
  // use, address not local or not an address), std::invalid_argument on nonsensical limits.
  WebSocketServer(std::string host, std::uint16_t port, LinkLimits limits = {});
  ~WebSocketServer();  // stop()
  WebSocketServer(const WebSocketServer&) = delete;
  WebSocketServer& operator=(const WebSocketServer&) = delete;

  std::uint16_t port() const;  // the port actually bound
  const LinkLimits& limits() const;

  // Frames received and connection events (opened, closed) since the previous call, in arrival
  // order. Frames of one connection come in the order its peer sent them, between its opened
  // and its closed event.
  // `max_bytes`: at most this much text (at least one item), the rest left for the next call,
  // so that a flood cannot hold the owner's loop for long. A message counts for its size as
  // received, whatever the frame hook did to its text.
  std::vector<Incoming> drain(std::size_t max_bytes = std::numeric_limits<std::size_t>::max());

  // Sets (or, empty, removes) the hook the io thread runs on every received message before
  // queuing it (see FrameHook), one message at a time whatever the connection. It must not
  // block, nor call into the server. Messages queued before it is set are not run through it,
  // so the owner still handles messages with `decoded` empty. Waits for a call of the previous
  // hook in progress to end; that one is not called again.
  void set_frame_hook(FrameHook hook);

  // Queues a text frame for one connection; never blocks. False when the connection is not open
  // (unknown, closed, or closing), counted in dropped_offline. A full queue (max_queue frames or
  // max_queue_bytes) drops its oldest waiting frames (dropped_out).
  bool send(ConnectionId connection, std::string text);
  // The same with text shared between connections: one copy however many receive it (the
  // broker's fan-out to subscribers). A null `text` is dropped (dropped_offline).
  bool send(ConnectionId connection, SharedText text);
  // Queues one text frame for every open connection (one shared copy); returns how many.
  std::size_t broadcast(std::string text);
  // Closes a connection gracefully: what is already queued is written, then the close
  // handshake (1000); a peer that does not cooperate is cut after handshake_timeout. Later
  // send()s to it are dropped. A closed event follows.
  void close(ConnectionId connection);
  // Open connections (handshake completed, not yet closed).
  std::vector<ConnectionId> connections() const;
  std::size_t connection_count() const;

  LinkStats stats() const;

  // Stops accepting, closes every connection (close handshake 1001 where the peer is keeping
  // up, cut otherwise, at most ~50 ms) and joins the io thread. Idempotent. After it, send()
  // and broadcast() drop; drain() returns what was received before.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace robocoop::environment::connectors
