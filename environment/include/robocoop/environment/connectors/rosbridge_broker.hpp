#pragma once
// The server side of the rosbridge v2 protocol (DESIGN.md §10): the publish/subscribe hub with
// which `robocoop serve-sim` exposes its simulated robots as a rosbridge_server would, so that
// `robocoop agent` processes and any rosbridge client (roslibjs) can drive them. It routes JSON;
// it does not decode messages: the simulation decodes what it take()s with the protocol codecs.
//
// Two sides. The local side (the simulation) advertise()s the topics it publish()es and
// listen()s to the topics it take()s from. Clients advertise, publish, subscribe, unsubscribe
// and unadvertise over WebSocket (spec §3.2.1-§3.2.5, ROSBRIDGE_PROTOCOL.md in
// RobotWebTools/rosbridge_suite). A client's publish goes to the local side if it listens to
// the topic and to every client subscribed to it, the publisher included when it is subscribed
// (ROS semantics: a node subscribed to a topic it publishes receives its own messages;
// receivers filter their own). That is how swarm messages travel between agents on a shared
// topic. A topic the local side reserves (advertise(..., Publishers::local_only)) is its own:
// clients may subscribe to it, but their advertise and publish on it are refused, so that no
// client can pass for the simulation (spoof a robot's odometry to the agents).
//
// A message is encoded once, and the one text is shared by every subscriber it goes to, in the
// link's queues as in the broker's (WebSocketServer::send(ConnectionId, SharedText)): the
// publish frame carries no subscription id, as rosbridge_server's do not, so every subscriber's
// frame is the same.
//
// Not thread-safe: every member is called from one thread (the simulation's). The broker runs
// no thread of its own and calls nothing back: the owner polls; the WebSocketServer's io thread
// does the network.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "robocoop/environment/connectors/websocket_link.hpp"

namespace robocoop::environment::connectors {

struct BrokerLimits {
  // A connection sending more than this many bad frames in a row (malformed JSON, an unknown
  // op, a field of the wrong type, ...) is closed. A good frame, or a well-formed op this
  // broker does not support, ends the row.
  std::size_t max_bad_frames_in_a_row = 20;
  // Messages kept per listened topic between two take()s; the oldest is dropped beyond.
  std::size_t local_queue = 64;
  // Bytes kept per listened topic between two take()s, counted as the frames' text (their
  // decoded JSON takes a few times that); the oldest is dropped beyond. The newest message is
  // always kept, alone if need be (it is what take_latest() wants; the link's max_frame_bytes
  // bounds it), so the budget is exceeded by at most one message.
  std::size_t max_local_queue_bytes = std::size_t{1} << 20;
  // Topics one connection may subscribe to plus topics it may advertise; one more is refused
  // with a status error. Bounds what one peer can make the broker remember.
  std::size_t max_topics_per_connection = 256;
  // Subscription ids one connection may hold on one topic (spec §3.2.4: several components of
  // a client subscribe to a topic each with its own id).
  std::size_t max_subscription_ids = 32;
  // A subscription's queue_length is clamped to this (the protocol allows 10000; pending
  // messages of throttled subscriptions are held here, not in the link).
  std::size_t max_queue_length = 100;
  // Byte budgets of those pending messages, per subscription (a connection's ids on a topic)
  // and per connection over all its subscriptions. Beyond one, the oldest pending messages (the
  // connection's oldest, whatever the topic, for the connection's budget) are dropped until it
  // holds again or only the message just queued is left: a budget is exceeded by at most one
  // message. A text shared by several subscriptions counts whole for each of them: the sum
  // bounds the memory held from above, and what one connection may hold does not depend on
  // what the others hold. 0: one message at most.
  std::size_t max_pending_bytes_per_subscription = std::size_t{4} << 20;
  std::size_t max_pending_bytes_per_connection = std::size_t{16} << 20;
  // Longer topic names are refused (a bad frame).
  std::size_t max_topic_bytes = 1024;
};

struct BrokerStats {
  std::uint64_t bad_frames = 0;             // malformed, unknown op, wrong field type, ...
  std::uint64_t unsupported_ops = 0;        // well-formed ops not served (call_service, ...)
  std::uint64_t closed_for_bad_frames = 0;  // connections closed for bad frames in a row
  std::uint64_t refused = 0;                // ops refused: type mismatch, limits, compression,
                                            //   a reserved topic
  std::uint64_t routed = 0;                 // client publishes accepted and routed
  std::uint64_t published = 0;              // local publish() calls
  std::uint64_t delivered = 0;              // publish frames queued for subscribed clients
  std::uint64_t dropped_by_throttle = 0;    // not sent: too soon, or pushed out of queue_length
  std::uint64_t dropped_by_budget = 0;      // pending, pushed out by a byte budget
  std::uint64_t encoded = 0;                // publish frames encoded: one per message that has
  std::uint64_t encoded_bytes = 0;          //   subscribers, whatever their number
  std::uint64_t received_local = 0;         // client messages queued for take()
  std::uint64_t dropped_local = 0;          // pushed out of a full local queue (messages, bytes)
  std::uint64_t status_sent = 0;            // status ops sent to clients
  std::uint64_t connections = 0;            // open connections now
  std::uint64_t pending_bytes = 0;          // now, held by throttled subscriptions (per holder)
  std::uint64_t local_bytes = 0;            // now, client messages waiting for take()
  LinkStats link;                           // the WebSocketServer's counters
};

// One connection, for logs and tests.
struct BrokerConnectionStats {
  ConnectionId id = 0;
  std::string peer;  // "127.0.0.1:40312"
  std::uint64_t bad_frames = 0;
  std::uint64_t bad_frames_in_a_row = 0;
  std::uint64_t unsupported_ops = 0;
  std::size_t subscriptions = 0;   // topics subscribed
  std::size_t advertisements = 0;  // topics advertised
  std::size_t pending_bytes = 0;   // held by its throttled subscriptions
};

// Who may publish on a topic the local side advertises.
enum class Publishers {
  anyone,      // clients too, as on a rosbridge_server
  local_only,  // the local side alone: a client's advertise or publish is refused
};

class RosbridgeBroker {
 public:
  // Listens on host:port (port 0 = ephemeral); throws as WebSocketServer does, and
  // std::invalid_argument when local_queue, max_topics_per_connection, max_subscription_ids or
  // max_topic_bytes is 0 (max_bad_frames_in_a_row 0 closes at the first bad frame).
  RosbridgeBroker(std::string host, std::uint16_t port, LinkLimits limits = {},
                  BrokerLimits broker_limits = {});
  ~RosbridgeBroker();
  RosbridgeBroker(const RosbridgeBroker&) = delete;
  RosbridgeBroker& operator=(const RosbridgeBroker&) = delete;

  std::uint16_t port() const;

  // --- Local side ------------------------------------------------------------------------------
  // Types are compared by their ROS 1 spelling ("pkg/msg/Type" == "pkg/Type"). A type declared
  // here is the topic's type for good: it overrides what clients declared before, and a client
  // subscribe or advertise naming another type is refused. Declaring one topic with two types
  // locally throws std::invalid_argument.

  // Declares a topic the simulation publishes. Publishers::local_only reserves it for good
  // (a later advertise() does not lift it): a client's advertise or publish on it is answered
  // with a status error, counted in refused, and the message goes nowhere, whatever the client
  // advertised before. A topic cannot be both reserved and listen()ed (std::invalid_argument).
  void advertise(std::string_view topic, std::string_view type,
                 Publishers publishers = Publishers::anyone);
  // Sends msg (a JSON object, else std::invalid_argument) to every client subscribed to the
  // topic, subject to each subscription's throttle_rate and queue_length; encoded once. A topic
  // not advertised is published all the same (it only has no type). Returns the number of
  // subscriptions it was sent or queued to.
  std::size_t publish(std::string_view topic, const nlohmann::json& msg);
  // Declares a topic the simulation reads; from now on client publishes on it are queued for
  // take() (at most BrokerLimits::local_queue and max_local_queue_bytes, oldest dropped).
  void listen(std::string_view topic, std::string_view type);
  // The messages (msg objects) clients published on a listened topic since the previous call,
  // oldest first; empty for a topic not listened.
  std::vector<nlohmann::json> take(std::string_view topic);
  // The newest of them, the others discarded; nullopt when there is none.
  std::optional<nlohmann::json> take_latest(std::string_view topic);

  // --- Network ---------------------------------------------------------------------------------
  // Handles everything received since the previous call, and sends the queued messages of
  // throttled subscriptions that are due. Cheap when idle; meant to be called every
  // simulation step (up to ~1 kHz).
  void poll();

  // Connections subscribed to `topic` (one per connection, whatever its subscription ids):
  // serve-sim skips encoding a message nobody would receive.
  std::size_t subscribers(std::string_view topic) const;
  // Topics the broker keeps state for: declared locally, or subscribed or advertised by a
  // client. Client-only topics are forgotten when their last client leaves.
  std::size_t topic_count() const;
  // The type known for a topic (ROS 1 spelling), empty when none.
  std::string topic_type(std::string_view topic) const;

  BrokerStats stats() const;
  std::vector<BrokerConnectionStats> connections() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace robocoop::environment::connectors
