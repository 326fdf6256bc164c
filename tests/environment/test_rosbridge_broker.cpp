// RosbridgeBroker, the rosbridge v2 server side of serve-sim: real sockets on 127.0.0.1 with
// ephemeral ports, WebSocketClient peers speaking the protocol, and one raw socket peer that
// never reads.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "robocoop/environment/connectors/rosbridge_broker.hpp"
#include "robocoop/environment/connectors/rosbridge_protocol.hpp"
#include "robocoop/environment/connectors/websocket_client.hpp"

namespace {

using namespace robocoop::environment::connectors;
using namespace std::chrono_literals;
using nlohmann::json;
using Kind = Incoming::Kind;

constexpr auto kDeadline = 5s;
const Backoff kFast{0.01, 0.05, 2.0};

std::string url_of(std::uint16_t port) {
  return "ws://127.0.0.1:" + std::to_string(port) + "/";
}

std::string subscribe(const std::string& topic, std::optional<std::string> id = std::nullopt,
                      std::optional<std::string> type = std::nullopt, std::int64_t throttle = 0,
                      std::int64_t queue = 0) {
  Subscribe s;
  s.topic = topic;
  s.id = std::move(id);
  s.type = std::move(type);
  s.throttle_rate = throttle;
  s.queue_length = queue;
  return encode(s);
}

std::string unsubscribe(const std::string& topic, std::optional<std::string> id = std::nullopt) {
  return encode(Unsubscribe{topic, std::move(id)});
}

std::string advertise(const std::string& topic, const std::string& type,
                      std::optional<std::string> id = std::nullopt) {
  return encode(Advertise{topic, type, std::move(id)});
}

std::string publish(const std::string& topic, json msg) {
  return encode(Publish{topic, std::move(msg), std::nullopt});
}

json text_msg(const std::string& data) {
  return json{{"data", data}};
}

// A protocol peer: a WebSocketClient and everything it has received, parsed.
struct Peer {
  WebSocketClient ws;
  std::vector<json> got;
  std::vector<std::string> raw;  // the same frames, as received
  std::size_t opened = 0;
  std::size_t closed = 0;

  explicit Peer(std::uint16_t port, LinkLimits limits = {}, std::vector<std::string> greeting = {})
      : ws(url_of(port), limits, kFast, std::move(greeting)) {}

  void pull() {
    for (Incoming& i : ws.drain()) {
      if (i.kind == Kind::opened) ++opened;
      if (i.kind == Kind::closed) ++closed;
      if (i.kind == Kind::message) {
        got.push_back(json::parse(i.text));
        raw.push_back(std::move(i.text));
      }
    }
  }
  std::vector<json> ops(const std::string& op) const {
    std::vector<json> out;
    for (const json& j : got)
      if (j.value("op", "") == op) out.push_back(j);
    return out;
  }
  std::vector<json> statuses() const { return ops("status"); }
  // The msg objects received on `topic`, in order.
  std::vector<json> msgs(const std::string& topic) const {
    std::vector<json> out;
    for (const json& j : ops("publish"))
      if (j.value("topic", "") == topic) out.push_back(j.at("msg"));
    return out;
  }
  std::size_t count(const std::string& topic) const {  // msgs(topic).size(), without copies
    std::size_t n = 0;
    for (const json& j : got) n += j.value("op", "") == "publish" && j.value("topic", "") == topic;
    return n;
  }
  std::vector<std::string> data(const std::string& topic) const {
    std::vector<std::string> out;
    for (const json& m : msgs(topic)) out.push_back(m.value("data", "?"));
    return out;
  }
};

class Broker : public ::testing::Test {
 protected:
  void start(LinkLimits link = {}, BrokerLimits limits = {}) {
    broker = std::make_unique<RosbridgeBroker>("127.0.0.1", 0, link, limits);
  }

  // Polls the broker and drains every peer until `done` holds or the deadline passes.
  template <typename Pred>
  bool until(Pred done, std::chrono::steady_clock::duration limit = kDeadline) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    for (;;) {
      broker->poll();
      for (auto& p : peers) p->pull();
      if (done()) return true;
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(1ms);
    }
  }

  // A new peer, connected and known to the broker.
  Peer& connect(LinkLimits limits = {}) {
    const std::size_t before = broker->stats().connections;
    peers.push_back(std::make_unique<Peer>(broker->port(), limits));
    Peer& p = *peers.back();
    EXPECT_TRUE(until([&] { return p.ws.connected() && broker->stats().connections > before; }));
    return p;
  }

  // Sends a marker through `topic` (which `p` subscribes) and waits for it: everything the
  // broker sent `p` before is then in `p.got`, since one connection's frames stay in order.
  bool settle(Peer& p, const std::string& topic) {
    const std::string mark = "mark-" + std::to_string(++marks_);
    broker->publish(topic, text_msg(mark));
    return until([&] {
      const auto d = p.data(topic);
      return !d.empty() && d.back() == mark;
    });
  }

  std::unique_ptr<RosbridgeBroker> broker;
  std::vector<std::unique_ptr<Peer>> peers;  // destroyed before the broker

 private:
  int marks_ = 0;
};

// ------------------------------------------------------------------------------ routing

TEST_F(Broker, LocalPublishReachesSubscribersOnlyUntilTheyUnsubscribe) {
  start();
  broker->advertise("/R1/odom", kOdometryType);
  Peer& a = connect();
  Peer& b = connect();
  a.ws.send(subscribe("/R1/odom", "odom:1", "nav_msgs/msg/Odometry"));
  a.ws.send(subscribe("/mark/a"));
  b.ws.send(subscribe("/mark/b"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/R1/odom") == 1; }));

  OdometryMessage odom;
  odom.stamp = 12.5;
  odom.pose = {1.0, -2.0, 0.5};
  odom.twist = {0.3, 0.1};
  EXPECT_EQ(broker->publish("/R1/odom", encode_odometry(odom, RosVersion::ros2)), 1u);
  ASSERT_TRUE(until([&] { return a.msgs("/R1/odom").size() == 1; }));
  const auto decoded = decode_odometry(a.msgs("/R1/odom")[0]);
  ASSERT_TRUE(std::holds_alternative<OdometryMessage>(decoded));
  EXPECT_NEAR(std::get<OdometryMessage>(decoded).pose.theta, 0.5, 1e-12);
  EXPECT_EQ(std::get<OdometryMessage>(decoded).stamp, 12.5);
  ASSERT_TRUE(until([&] { return broker->subscribers("/mark/b") == 1; }));
  ASSERT_TRUE(settle(b, "/mark/b"));
  EXPECT_TRUE(b.msgs("/R1/odom").empty());

  a.ws.send(unsubscribe("/R1/odom", "odom:1"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/R1/odom") == 0; }));
  EXPECT_EQ(broker->publish("/R1/odom", encode_odometry(odom, RosVersion::ros2)), 0u);
  ASSERT_TRUE(settle(a, "/mark/a"));
  EXPECT_EQ(a.msgs("/R1/odom").size(), 1u);
  EXPECT_TRUE(a.statuses().empty());
  EXPECT_EQ(broker->stats().published, 4u);  // two odometry messages, two marks
  EXPECT_EQ(broker->topic_count(), 3u);      // /R1/odom stays: declared locally
}

TEST_F(Broker, ClientPublishReachesListenerAndEverySubscriberIncludingThePublisher) {
  start();
  broker->listen("/robocoop/swarm", kStringType);
  broker->listen("/R1/cmd_vel", kTwistType);
  Peer& a = connect();
  Peer& b = connect();
  Peer& c = connect();
  for (Peer* p : {&a, &b}) {
    p->ws.send(advertise("/robocoop/swarm", "std_msgs/msg/String"));
    p->ws.send(subscribe("/robocoop/swarm", "swarm", "std_msgs/String"));
  }
  ASSERT_TRUE(until([&] { return broker->subscribers("/robocoop/swarm") == 2; }));

  robocoop::environment::SwarmMessage m;
  m.sender = 3;
  m.stamp = 1.5;
  a.ws.send(publish("/robocoop/swarm", encode_swarm_message(m)));
  m.sender = 4;
  b.ws.send(publish("/robocoop/swarm", encode_swarm_message(m)));
  // c publishes a command without advertising first: accepted, as rosbridge does.
  c.ws.send(publish("/R1/cmd_vel", encode_twist({0.25, -0.5})));

  std::vector<json> local;
  ASSERT_TRUE(until([&] {
    for (json& j : broker->take("/robocoop/swarm")) local.push_back(std::move(j));
    return a.msgs("/robocoop/swarm").size() == 2 && b.msgs("/robocoop/swarm").size() == 2 &&
           local.size() == 2 && broker->stats().routed == 3;
  }));
  for (const Peer* p : {&a, &b}) {
    std::vector<std::uint32_t> senders;
    for (const json& msg : p->msgs("/robocoop/swarm")) {
      const auto s = decode_swarm_message(msg);
      ASSERT_TRUE(std::holds_alternative<robocoop::environment::SwarmMessage>(s));
      senders.push_back(std::get<robocoop::environment::SwarmMessage>(s).sender);
    }
    std::sort(senders.begin(), senders.end());
    EXPECT_EQ(senders, (std::vector<std::uint32_t>{3, 4}));
  }
  EXPECT_TRUE(c.got.empty());
  const auto cmd = broker->take_latest("/R1/cmd_vel");
  ASSERT_TRUE(cmd);
  const auto twist = decode_twist(*cmd);
  ASSERT_TRUE(std::holds_alternative<robocoop::behaviours::Twist>(twist));
  EXPECT_EQ(std::get<robocoop::behaviours::Twist>(twist).v, 0.25);
  EXPECT_FALSE(broker->take_latest("/R1/cmd_vel"));
  EXPECT_TRUE(broker->take("/robocoop/swarm").empty());
  EXPECT_EQ(broker->stats().received_local, 3u);
  EXPECT_EQ(broker->stats().delivered, 4u);
}

TEST_F(Broker, LocalQueueKeepsTheNewest) {
  BrokerLimits limits;
  limits.local_queue = 4;
  start({}, limits);
  broker->listen("/R1/cmd_vel", kTwistType);
  Peer& a = connect();
  for (int i = 0; i < 10; ++i) a.ws.send(publish("/R1/cmd_vel", encode_twist({0.1 * i, 0.0})));
  ASSERT_TRUE(until([&] { return broker->stats().routed == 10; }));
  const auto got = broker->take("/R1/cmd_vel");
  ASSERT_EQ(got.size(), 4u);
  EXPECT_DOUBLE_EQ(got.front()["linear"]["x"].get<double>(), 0.6);
  EXPECT_DOUBLE_EQ(got.back()["linear"]["x"].get<double>(), 0.1 * 9);
  EXPECT_EQ(broker->stats().dropped_local, 6u);
}

TEST_F(Broker, LocalQueueKeepsTheNewestWithinItsByteBudget) {
  BrokerLimits limits;
  limits.max_local_queue_bytes = 10000;
  start({}, limits);
  broker->listen("/R1/cmd_vel", kTwistType);
  Peer& a = connect();
  const auto frame = [](int i, std::size_t size) {
    return publish("/R1/cmd_vel", text_msg(std::to_string(i) + std::string(size, 'c')));
  };
  const std::size_t bytes = frame(0, 3000).size();  // three fit in 10,000, four do not
  for (int i = 0; i < 10; ++i) a.ws.send(frame(i, 3000));
  ASSERT_TRUE(until([&] { return broker->stats().routed == 10; }));
  EXPECT_EQ(broker->stats().local_bytes, 3 * bytes);
  EXPECT_EQ(broker->stats().dropped_local, 7u);
  const auto got = broker->take("/R1/cmd_vel");
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got.front()["data"].get<std::string>()[0], '7');
  EXPECT_EQ(got.back()["data"].get<std::string>()[0], '9');
  EXPECT_EQ(broker->stats().local_bytes, 0u);
  // A message over the budget by itself is kept, alone: the newest is what the local side wants.
  a.ws.send(frame(1, 3000));
  a.ws.send(frame(2, 20000));
  ASSERT_TRUE(until([&] { return broker->stats().routed == 12; }));
  EXPECT_EQ(broker->stats().local_bytes, frame(2, 20000).size());
  const auto big = broker->take_latest("/R1/cmd_vel");
  ASSERT_TRUE(big);
  EXPECT_EQ((*big)["data"].get<std::string>().size(), 20001u);
  EXPECT_EQ(broker->stats().local_bytes, 0u);
  EXPECT_EQ(broker->stats().dropped_local, 8u);
}

// ----------------------------------------------------------------------------- throttling

TEST_F(Broker, ThrottleRateWithoutQueueDropsWhatComesTooSoon) {
  start();
  Peer& a = connect();
  a.ws.send(subscribe("/fast", "t", std::nullopt, 200));
  a.ws.send(subscribe("/mark"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/mark") == 1; }));
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 10; ++i) broker->publish("/fast", text_msg(std::to_string(i)));
  ASSERT_TRUE(settle(a, "/mark"));
  EXPECT_EQ(a.data("/fast"), (std::vector<std::string>{"0"}));
  EXPECT_EQ(broker->stats().dropped_by_throttle, 9u);
  // Once throttle_rate has passed, the next message goes through.
  ASSERT_TRUE(until([&] { return std::chrono::steady_clock::now() - t0 > 210ms; }));
  broker->publish("/fast", text_msg("late"));
  ASSERT_TRUE(until([&] { return a.data("/fast").size() == 2; }));
  EXPECT_EQ(a.data("/fast").back(), "late");
}

TEST_F(Broker, ThrottleRateWithQueueSendsTheNewestAtThatRate) {
  start();
  Peer& a = connect();
  // Two ids on one topic: the lowest throttle_rate and the highest queue_length win (§3.2.4).
  a.ws.send(subscribe("/q", "slow", std::nullopt, 1000, 1));
  a.ws.send(subscribe("/q", "fast", std::nullopt, 150, 2));
  // Both subscribe ops have been handled once a later one is.
  a.ws.send(subscribe("/mark"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/mark") == 1; }));
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 1; i <= 5; ++i) broker->publish("/q", text_msg(std::to_string(i)));
  ASSERT_TRUE(until([&] { return a.data("/q").size() == 3; }));
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(a.data("/q"), (std::vector<std::string>{"1", "4", "5"}));
  EXPECT_GE(elapsed, 290ms);  // 4 and 5 left the queue 150 ms apart, after 1
  EXPECT_EQ(broker->stats().dropped_by_throttle, 2u);
  // Unsubscribing one id keeps the other.
  a.ws.send(unsubscribe("/q", "fast"));
  a.ws.send(subscribe("/mark2"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/mark2") == 1; }));
  EXPECT_EQ(broker->subscribers("/q"), 1u);
  a.ws.send(unsubscribe("/q", "slow"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/q") == 0; }));
}

// A message of `size` bytes of data, its first bytes naming it: `prefix` and `n`.
json sized_msg(std::string prefix, std::size_t size, int n = -1) {
  if (n >= 0) prefix += std::to_string(n);
  prefix.resize(size, '.');
  return text_msg(prefix);
}

TEST_F(Broker, PendingMessagesOfASubscriptionStayWithinItsByteBudget) {
  BrokerLimits limits;
  limits.max_pending_bytes_per_subscription = 100000;
  start({}, limits);
  Peer& a = connect();
  a.ws.send(subscribe("/huge", "h", std::nullopt, 10000, 10));
  a.ws.send(subscribe("/big", "b", std::nullopt, 100, 100));
  ASSERT_TRUE(until([&] { return broker->subscribers("/big") == 1; }));
  // One message larger than the budget is still queued, alone.
  broker->publish("/huge", sized_msg("h0", 1000));  // goes out at once
  broker->publish("/huge", sized_msg("h1", 1000));
  broker->publish("/huge", sized_msg("h2", 150000));
  EXPECT_GT(broker->stats().pending_bytes, 150000u);
  EXPECT_LT(broker->stats().pending_bytes, 150100u);
  EXPECT_EQ(broker->stats().dropped_by_budget, 1u);
  a.ws.send(unsubscribe("/huge"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/huge") == 0; }));
  EXPECT_EQ(broker->stats().pending_bytes, 0u);

  // 20 messages of ~20 KB: the first goes out at once, four fit in the budget behind it.
  for (int i = 0; i < 20; ++i)
    broker->publish("/big", sized_msg("m", 20000, 100 + i));
  const std::uint64_t held = broker->stats().pending_bytes;
  EXPECT_GT(held, 4 * 20000u);
  EXPECT_LE(held, 100000u);
  EXPECT_EQ(broker->stats().dropped_by_budget, 1u + 15u);
  EXPECT_EQ(broker->stats().dropped_by_throttle, 0u);
  ASSERT_EQ(broker->connections().size(), 1u);
  EXPECT_EQ(broker->connections()[0].pending_bytes, held);
  // The oldest were dropped: the newest four follow the first, one per throttle_rate.
  ASSERT_TRUE(until([&] { return a.count("/big") == 5; }));
  std::vector<std::string> names;
  for (const std::string& d : a.data("/big")) names.push_back(d.substr(0, 4));
  EXPECT_EQ(names, (std::vector<std::string>{"m100", "m116", "m117", "m118", "m119"}));
  EXPECT_EQ(broker->stats().pending_bytes, 0u);
  EXPECT_EQ(a.data("/huge").size(), 1u);
}

TEST_F(Broker, PendingMessagesOfAConnectionStayWithinItsByteBudgetOldestDroppedFirst) {
  BrokerLimits limits;
  limits.max_pending_bytes_per_connection = 250000;  // 12 messages of ~20 KB
  start({}, limits);
  Peer& a = connect();
  Peer& b = connect();  // on the same topics, unthrottled: loses nothing
  for (int t = 0; t < 5; ++t) {
    a.ws.send(subscribe("/big/" + std::to_string(t), "q", std::nullopt, 100, 100));
    b.ws.send(subscribe("/big/" + std::to_string(t)));
  }
  ASSERT_TRUE(until([&] {
    for (int t = 0; t < 5; ++t)
      if (broker->subscribers("/big/" + std::to_string(t)) != 2) return false;
    return true;
  }));
  // Ten rounds over the five topics: each first message goes out at once, then 45 wait, of
  // which the connection keeps the newest 12 (rounds 9 and 8, and 7 on topics 3 and 4).
  for (int r = 0; r < 10; ++r)
    for (int t = 0; t < 5; ++t)
      broker->publish("/big/" + std::to_string(t), sized_msg("r", 20000, 100 + 10 * r + t));
  const std::uint64_t held = broker->stats().pending_bytes;
  EXPECT_LE(held, 250000u);
  EXPECT_GT(held, 12 * 20000u);
  EXPECT_EQ(broker->stats().dropped_by_budget, 33u);
  ASSERT_EQ(broker->connections().size(), 2u);
  EXPECT_EQ(broker->connections()[0].pending_bytes, held);  // a's (ids in accept order)
  EXPECT_EQ(broker->connections()[1].pending_bytes, 0u);
  ASSERT_TRUE(until([&] {
    std::size_t n = 0;
    for (int t = 0; t < 5; ++t) n += a.count("/big/" + std::to_string(t));
    return n == 5 + 12;
  }));
  for (int t = 0; t < 5; ++t) {
    const std::string topic = "/big/" + std::to_string(t);
    std::vector<std::string> rounds;
    for (const std::string& d : a.data(topic)) rounds.push_back(d.substr(2, 1));  // "r1RT..."
    std::vector<std::string> expected = {"0", "8", "9"};
    if (t >= 3) expected = {"0", "7", "8", "9"};
    EXPECT_EQ(rounds, expected) << topic;
    EXPECT_EQ(b.count(topic), 10u) << topic;
  }
  EXPECT_EQ(broker->stats().pending_bytes, 0u);
}

TEST_F(Broker, PendingBytesAreReleasedWithTheirSubscription) {
  start();
  Peer& a = connect();
  a.ws.send(subscribe("/q", "q", std::nullopt, 10000, 10));
  a.ws.send(subscribe("/r", "r", std::nullopt, 10000, 10));
  ASSERT_TRUE(until([&] { return broker->subscribers("/r") == 1; }));
  for (int i = 0; i < 5; ++i) {
    broker->publish("/q", sized_msg("q", 1000));
    broker->publish("/r", sized_msg("r", 1000));
  }
  const std::uint64_t both = broker->stats().pending_bytes;
  EXPECT_GT(both, 8 * 1000u);
  a.ws.send(unsubscribe("/q"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/q") == 0; }));
  EXPECT_EQ(broker->stats().pending_bytes, both / 2);
  EXPECT_EQ(broker->connections()[0].pending_bytes, both / 2);
  a.ws.stop();
  ASSERT_TRUE(until([&] { return broker->stats().connections == 0; }));
  EXPECT_EQ(broker->stats().pending_bytes, 0u);
}

// ------------------------------------------------------------------------------- sharing

TEST_F(Broker, AMessageIsEncodedOnceForAllItsSubscribers) {
  start();
  std::vector<Peer*> subs;
  for (int i = 0; i < 4; ++i) subs.push_back(&connect());
  Peer& pub = connect();
  // One subscriber throttled: the second message waits in its queue, the same text still.
  subs[0]->ws.send(subscribe("/fan", "slow", std::nullopt, 50, 10));
  for (std::size_t i = 1; i < subs.size(); ++i) subs[i]->ws.send(subscribe("/fan"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/fan") == 4; }));
  const json big = sized_msg("local", 50000);
  EXPECT_EQ(broker->publish("/fan", big), 4u);
  pub.ws.send(publish("/fan", sized_msg("client", 50000)));  // routed to the others alike
  ASSERT_TRUE(until([&] {
    for (const Peer* p : subs)
      if (p->count("/fan") != 2) return false;
    return true;
  }));
  ASSERT_EQ(subs[0]->raw.size(), 2u);
  for (const Peer* p : subs) EXPECT_EQ(p->raw, subs[0]->raw);  // the very same text
  EXPECT_EQ(subs[0]->msgs("/fan")[0], big);
  EXPECT_TRUE(pub.got.empty());
  // Two texts encoded, however many subscribers they went to.
  EXPECT_EQ(broker->stats().encoded, 2u);
  EXPECT_EQ(broker->stats().encoded_bytes, subs[0]->raw[0].size() + subs[0]->raw[1].size());
  EXPECT_EQ(broker->stats().delivered, 8u);
}

// ------------------------------------------------------------------------------- reserved

TEST_F(Broker, ReservedTopicsRefuseClientAdvertiseAndPublish) {
  start();
  broker->advertise("/R1/odom", kOdometryType, Publishers::local_only);
  broker->advertise("/R1/odom", kOdometryType);  // a reservation is for good
  broker->listen("/R1/cmd_vel", kTwistType);
  EXPECT_THROW(broker->listen("/R1/odom", kOdometryType), std::invalid_argument);
  EXPECT_THROW(broker->advertise("/R1/cmd_vel", kTwistType, Publishers::local_only),
               std::invalid_argument);
  Peer& spoofer = connect();
  Peer& agent = connect();
  agent.ws.send(subscribe("/R1/odom", "o", "nav_msgs/Odometry"));  // subscribing is fine
  agent.ws.send(advertise("/robocoop/swarm", "std_msgs/String"));
  agent.ws.send(subscribe("/robocoop/swarm"));
  ASSERT_TRUE(until([&] {
    return broker->subscribers("/R1/odom") == 1 && broker->subscribers("/robocoop/swarm") == 1;
  }));

  OdometryMessage odom;
  odom.stamp = 99.0;
  odom.pose = {4.0, 4.0, 0.0};
  spoofer.ws.send(advertise("/R1/odom", "nav_msgs/msg/Odometry", "adv"));
  Publish p{"/R1/odom", encode_odometry(odom, RosVersion::ros2), "pub"};
  spoofer.ws.send(encode(p));
  spoofer.ws.send(publish("/R1/cmd_vel", encode_twist({0.1, 0.0})));  // its own robot's: fine
  ASSERT_TRUE(until([&] { return spoofer.statuses().size() == 2; }));
  EXPECT_EQ(spoofer.statuses()[0]["id"], "adv");
  EXPECT_EQ(spoofer.statuses()[1]["id"], "pub");
  for (const json& st : spoofer.statuses()) {
    EXPECT_EQ(st["level"], "error");
    EXPECT_NE(st["msg"].get<std::string>().find("/R1/odom"), std::string::npos) << st;
  }
  EXPECT_EQ(broker->stats().refused, 2u);
  EXPECT_EQ(broker->connections()[0].advertisements, 0u);
  // The swarm topic stays the clients'.
  spoofer.ws.send(advertise("/robocoop/swarm", "std_msgs/String"));
  spoofer.ws.send(publish("/robocoop/swarm", text_msg("hello")));
  ASSERT_TRUE(until([&] { return agent.count("/robocoop/swarm") == 1; }));
  // The spoofed odometry went nowhere: the agent has only the simulation's.
  ASSERT_TRUE(settle(agent, "/R1/odom"));
  EXPECT_EQ(agent.count("/R1/odom"), 1u);
  EXPECT_TRUE(agent.statuses().empty());
  EXPECT_TRUE(broker->take("/R1/odom").empty());
  EXPECT_TRUE(broker->take_latest("/R1/cmd_vel"));
  EXPECT_EQ(broker->stats().routed, 2u);  // the command and the swarm message
  EXPECT_EQ(broker->stats().refused, 2u);
}

// ----------------------------------------------------------------------------------- types

TEST_F(Broker, TypeMismatchIsAStatusErrorAndTheOpIsIgnored) {
  start();
  broker->advertise("/R1/odom", "nav_msgs/msg/Odometry");
  broker->listen("/R1/cmd_vel", kTwistType);
  EXPECT_EQ(broker->topic_type("/R1/odom"), "nav_msgs/Odometry");
  EXPECT_THROW(broker->advertise("/R1/odom", kStringType), std::invalid_argument);
  Peer& a = connect();
  Peer& b = connect();
  a.ws.send(subscribe("/R1/odom", "s1", "nav_msgs/Odometry"));  // same type, either spelling
  a.ws.send(subscribe("/R1/odom", "s2", "std_msgs/String"));
  a.ws.send(advertise("/R1/cmd_vel", "geometry_msgs/msg/Twist", "a1"));
  a.ws.send(advertise("/R1/cmd_vel", "std_msgs/String", "a2"));
  a.ws.send(advertise("/chat", "std_msgs/String", "a3"));  // a client-only topic gets a type
  ASSERT_TRUE(until([&] { return broker->topic_type("/chat") == "std_msgs/String"; }));
  b.ws.send(subscribe("/chat", "s3", "std_msgs/msg/Int32"));
  b.ws.send(advertise("/chat", "std_msgs/msg/String", "a4"));
  ASSERT_TRUE(until([&] { return a.statuses().size() == 2 && b.statuses().size() == 1; }));
  EXPECT_EQ(a.statuses()[0]["id"], "s2");
  EXPECT_EQ(a.statuses()[0]["level"], "error");
  EXPECT_NE(a.statuses()[0]["msg"].get<std::string>().find("nav_msgs/Odometry"), std::string::npos);
  EXPECT_EQ(a.statuses()[1]["id"], "a2");
  EXPECT_EQ(b.statuses()[0]["id"], "s3");
  ASSERT_TRUE(until([&] { return broker->stats().refused == 3; }));
  EXPECT_EQ(broker->subscribers("/R1/odom"), 1u);
  EXPECT_EQ(broker->subscribers("/chat"), 0u);
  EXPECT_EQ(broker->stats().bad_frames, 0u);
  // The client type lives as long as someone declares it.
  a.ws.send(encode(Unadvertise{"/chat", std::nullopt}));
  b.ws.send(encode(Unadvertise{"/chat", std::nullopt}));
  ASSERT_TRUE(until([&] { return broker->topic_count() == 2; }));
  EXPECT_EQ(broker->topic_type("/chat"), "");
  // Not advertised any more: a warning (§3.2.2), sent only at status level warning or info
  // (rosbridge's default level is error).
  b.ws.send(R"({"op":"set_level","level":"warning"})");
  b.ws.send(encode(Unadvertise{"/chat", "u1"}));
  ASSERT_TRUE(until([&] { return b.statuses().size() == 2; }));
  EXPECT_EQ(b.statuses()[1]["level"], "warning");
  EXPECT_EQ(b.statuses()[1]["id"], "u1");
}

// -------------------------------------------------------------------------------- bad input

TEST_F(Broker, BadFramesAreAnsweredAndCountedAndTheConnectionKept) {
  start();
  Peer& a = connect();
  const std::vector<std::string> bad = {
      "{not json",
      "[1,2]",
      R"({"op":"frobnicate","id":7})",
      R"({"op":"subscribe","topic":5,"id":"w1"})",
      R"({"op":"publish","topic":"/x","msg":[1]})",
      R"({"op":42})",
      R"({"op":"subscribe","topic":"/t","throttle_rate":-1,"id":"neg"})",
      std::string(200, '[') + std::string(200, ']'),
      R"({"op":"advertise","topic":"/t","type":"a/B","op":"x"})",  // duplicate key
  };
  for (const auto& f : bad) a.ws.send(f);
  ASSERT_TRUE(until([&] { return a.statuses().size() == bad.size(); }));
  for (const json& s : a.statuses()) EXPECT_EQ(s["level"], "error") << s;
  EXPECT_EQ(a.statuses()[2]["id"], "7");  // an integer id comes back as its decimal text
  EXPECT_EQ(a.statuses()[3]["id"], "w1");
  EXPECT_EQ(a.statuses()[6]["id"], "neg");
  EXPECT_FALSE(a.statuses()[0].contains("id"));
  EXPECT_EQ(broker->stats().bad_frames, bad.size());
  ASSERT_EQ(broker->connections().size(), 1u);
  EXPECT_EQ(broker->connections()[0].bad_frames, bad.size());
  EXPECT_EQ(broker->connections()[0].bad_frames_in_a_row, bad.size());

  // A real but unsupported op: answered, counted apart, and it ends the row.
  a.ws.send(R"({"op":"call_service","service":"/rosapi/topics","id":"c1"})");
  ASSERT_TRUE(until([&] { return a.statuses().size() == bad.size() + 1; }));
  EXPECT_EQ(a.statuses().back()["id"], "c1");
  EXPECT_EQ(broker->stats().unsupported_ops, 1u);
  EXPECT_EQ(broker->stats().bad_frames, bad.size());
  EXPECT_EQ(broker->connections()[0].bad_frames_in_a_row, 0u);

  // The connection still works; at status level "none" bad frames are counted silently.
  a.ws.send(R"({"op":"set_level","level":"none"})");
  a.ws.send("nonsense");
  a.ws.send(subscribe("/ok"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/ok") == 1; }));
  ASSERT_TRUE(settle(a, "/ok"));
  EXPECT_EQ(a.statuses().size(), bad.size() + 1);
  EXPECT_EQ(broker->stats().bad_frames, bad.size() + 1);
  EXPECT_EQ(a.closed, 0u);
}

TEST_F(Broker, TooManyBadFramesInARowCloseTheConnection) {
  start();
  Peer& a = connect();
  Peer& b = connect();
  b.ws.send(subscribe("/ok"));
  for (int i = 0; i < 25; ++i) a.ws.send("{bad " + std::to_string(i));
  ASSERT_TRUE(until([&] { return a.closed >= 1 && broker->stats().closed_for_bad_frames == 1; }));
  // 20 allowed in a row; the 21st is answered and closes; the rest are not looked at.
  EXPECT_EQ(a.statuses().size(), 21u);
  EXPECT_EQ(broker->stats().bad_frames, 21u);
  ASSERT_TRUE(until([&] { return broker->subscribers("/ok") == 1; }));
  ASSERT_TRUE(settle(b, "/ok"));
  EXPECT_EQ(b.closed, 0u);
  EXPECT_TRUE(b.statuses().empty());
  // The client reconnects; the new connection starts with a clean record.
  ASSERT_TRUE(until([&] { return a.opened == 2 && broker->stats().connections == 2; }));
  for (const auto& c : broker->connections()) EXPECT_EQ(c.bad_frames, 0u);
}

TEST_F(Broker, LimitsOnWhatOneConnectionMayDeclare) {
  BrokerLimits limits;
  limits.max_topics_per_connection = 3;
  limits.max_subscription_ids = 2;
  limits.max_topic_bytes = 16;
  start({}, limits);
  Peer& a = connect();
  a.ws.send(subscribe("/a", "1"));
  a.ws.send(subscribe("/a", "2"));
  a.ws.send(subscribe("/a", "3"));  // a third id on /a: refused
  a.ws.send(subscribe("/b"));
  a.ws.send(advertise("/c", "std_msgs/String"));
  a.ws.send(subscribe("/d", "4"));  // a fourth topic: refused
  a.ws.send(subscribe("/" + std::string(40, 'x'), "5"));
  Subscribe cbor;
  cbor.topic = "/a";
  cbor.compression = "cbor";
  cbor.id = "6";
  a.ws.send(encode(cbor));
  ASSERT_TRUE(until([&] { return a.statuses().size() == 4; }));
  EXPECT_EQ(a.statuses()[0]["id"], "3");
  EXPECT_EQ(a.statuses()[1]["id"], "4");
  EXPECT_EQ(a.statuses()[2]["id"], "5");
  EXPECT_EQ(a.statuses()[3]["id"], "6");
  EXPECT_EQ(broker->stats().refused, 3u);
  EXPECT_EQ(broker->stats().bad_frames, 1u);  // the long topic
  EXPECT_EQ(broker->subscribers("/d"), 0u);
  EXPECT_EQ(broker->topic_count(), 3u);
}

// ------------------------------------------------------------------------ connection churn

TEST_F(Broker, DisconnectDropsSubscriptionsAndAdvertisements) {
  start();
  broker->advertise("/R1/odom", kOdometryType);
  Peer& a = connect();
  a.ws.send(subscribe("/R1/odom", "o", "nav_msgs/Odometry", 100, 5));
  a.ws.send(subscribe("/R1/odom", "p"));
  a.ws.send(advertise("/chat", "std_msgs/String"));
  a.ws.send(subscribe("/chat", "c", std::nullopt, 1000, 10));
  ASSERT_TRUE(until([&] { return broker->subscribers("/chat") == 1; }));
  for (int i = 0; i < 5; ++i) broker->publish("/chat", text_msg("x"));  // some left queued
  EXPECT_EQ(broker->subscribers("/R1/odom"), 1u);
  EXPECT_EQ(broker->topic_count(), 2u);
  a.ws.stop();
  ASSERT_TRUE(until([&] { return broker->stats().connections == 0; }));
  EXPECT_EQ(broker->subscribers("/R1/odom"), 0u);
  EXPECT_EQ(broker->subscribers("/chat"), 0u);
  EXPECT_EQ(broker->topic_count(), 1u);
  EXPECT_EQ(broker->topic_type("/R1/odom"), "nav_msgs/Odometry");
}

TEST_F(Broker, ReconnectStormLeavesNothingBehind) {
  start();
  broker->advertise("/R1/odom", kOdometryType);
  for (int i = 0; i < 100; ++i) {
    const std::string own = "/storm/" + std::to_string(i);
    Peer p(broker->port(), {},
           {subscribe("/R1/odom", "o", "nav_msgs/Odometry"), advertise(own, "std_msgs/String"),
            subscribe(own, "s", std::nullopt, 50, 3)});
    ASSERT_TRUE(until([&] { return p.ws.connected(); })) << i;
    if (i % 2 == 0) {  // half of them are seen subscribed before they go
      ASSERT_TRUE(until([&] { return broker->subscribers(own) == 1; })) << i;
      broker->publish(own, text_msg("a"));
      broker->publish(own, text_msg("b"));  // queued behind throttle_rate
    }
    p.ws.stop();
  }
  ASSERT_TRUE(until([&] { return broker->stats().connections == 0; }));
  EXPECT_EQ(broker->topic_count(), 1u);
  EXPECT_EQ(broker->subscribers("/R1/odom"), 0u);
  EXPECT_GE(broker->stats().link.connections_opened, 100u);

  Peer& a = connect();
  a.ws.send(subscribe("/R1/odom"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/R1/odom") == 1; }));
  ASSERT_TRUE(settle(a, "/R1/odom"));
  EXPECT_TRUE(a.statuses().empty());
}

// A peer that completes the WebSocket handshake, subscribes, and then never reads a byte.
class StuckPeer {
 public:
  StuckPeer(std::uint16_t port, const std::string& first_frame) {
    fd_ = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) return;
    const int small = 4096;  // a tiny receive window fills at once
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
    timeval timeout{5, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(port);
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) return;
    const std::string request =
        "GET / HTTP/1.1\r\nHost: 127.0.0.1:" + std::to_string(port) +
        "\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
        "Sec-WebSocket-Key: dGhlIHNhbXBsZSBub25jZQ==\r\nSec-WebSocket-Version: 13\r\n\r\n";
    if (!write_all(request)) return;
    std::string response;  // byte by byte: nothing past the headers is consumed
    char c = 0;
    while (response.size() < 4096 && !response.ends_with("\r\n\r\n") && ::recv(fd_, &c, 1, 0) == 1)
      response += c;
    if (!response.starts_with("HTTP/1.1 101")) return;
    ok_ = write_all(masked_text_frame(first_frame));
  }
  ~StuckPeer() {
    if (fd_ >= 0) ::close(fd_);
  }
  StuckPeer(const StuckPeer&) = delete;
  StuckPeer& operator=(const StuckPeer&) = delete;
  bool ok() const { return ok_; }

 private:
  static std::string masked_text_frame(const std::string& text) {
    std::string f;
    f += static_cast<char>(0x81);  // FIN, text
    if (text.size() < 126) {
      f += static_cast<char>(0x80 | text.size());
    } else {
      f += static_cast<char>(0x80 | 126);
      f += static_cast<char>((text.size() >> 8) & 0xff);
      f += static_cast<char>(text.size() & 0xff);
    }
    const char mask[4] = {0x11, 0x22, 0x33, 0x44};
    f.append(mask, 4);
    for (std::size_t i = 0; i < text.size(); ++i) f += static_cast<char>(text[i] ^ mask[i % 4]);
    return f;
  }
  bool write_all(const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }

  int fd_ = -1;
  bool ok_ = false;
};

TEST_F(Broker, AClientThatNeverReadsDoesNotStallOthers) {
  LinkLimits link;
  link.max_queue = 16;
  start(link);
  Peer& a = connect();
  a.ws.send(subscribe("/big"));
  StuckPeer stuck(broker->port(), subscribe("/big"));
  ASSERT_TRUE(stuck.ok());
  ASSERT_TRUE(until([&] { return broker->subscribers("/big") == 2; }));
  const std::string payload(64 * 1024, 'z');
  std::size_t sent = 0;
  for (int batch = 0; batch < 30; ++batch) {
    for (int i = 0; i < 8; ++i) {
      EXPECT_EQ(broker->publish("/big", text_msg(payload)), 2u);
      ++sent;
    }
    ASSERT_TRUE(until([&] { return a.count("/big") == sent; }, 2s)) << batch;
  }
  // ~15 MiB offered to a peer that reads nothing: its queue overflowed, nobody else's did.
  EXPECT_GT(broker->stats().link.dropped_out, 0u);
  EXPECT_EQ(a.count("/big"), sent);
}

TEST_F(Broker, AnOversizedFrameClosesOnlyThatConnection) {
  LinkLimits link;
  link.max_frame_bytes = 4096;
  start(link);
  Peer& a = connect();
  Peer& b = connect();
  b.ws.send(subscribe("/ok"));
  ASSERT_TRUE(until([&] { return broker->subscribers("/ok") == 1; }));
  a.ws.send(publish("/ok", text_msg(std::string(10000, 'y'))));
  ASSERT_TRUE(until([&] { return a.closed >= 1; }));
  EXPECT_EQ(broker->stats().link.oversized, 1u);
  EXPECT_EQ(broker->stats().routed, 0u);
  ASSERT_TRUE(settle(b, "/ok"));
  EXPECT_EQ(b.closed, 0u);
  EXPECT_EQ(b.msgs("/ok").size(), 1u);  // only the marker
}

TEST(BrokerLimitsCheck, ZeroLimitsAreRefused) {
  BrokerLimits limits;
  limits.local_queue = 0;
  EXPECT_THROW(RosbridgeBroker("127.0.0.1", 0, {}, limits), std::invalid_argument);
}

TEST(BrokerLocal, PublishNeedsAnObject) {
  RosbridgeBroker broker("127.0.0.1", 0);
  EXPECT_THROW(broker.publish("/x", json::array()), std::invalid_argument);
  EXPECT_EQ(broker.publish("/x", json::object()), 0u);
  broker.poll();  // idle
  EXPECT_EQ(broker.stats().published, 1u);
  EXPECT_EQ(broker.topic_count(), 0u);
}

}  // namespace
