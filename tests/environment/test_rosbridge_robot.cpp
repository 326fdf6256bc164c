// RosbridgeRobot against a fake rosbridge peer (a WebSocketServer speaking the protocol layer's
// frames) on 127.0.0.1, ephemeral ports. The watchdog's wall clock is injected and frozen unless
// a test moves it, so no test waits for a timeout.
#include "robocoop/environment/connectors/rosbridge_robot.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "robocoop/environment/connectors/websocket_server.hpp"

namespace {

using namespace robocoop::environment::connectors;
using namespace std::chrono_literals;
using nlohmann::json;
using robocoop::behaviours::Pose2;
using robocoop::behaviours::Twist;
using robocoop::environment::Circle;
using robocoop::environment::Measurements;
using robocoop::environment::Polygon;
using robocoop::environment::RangeScan;
using robocoop::environment::SwarmMessage;
using robocoop::environment::Vec2;
using robocoop::environment::WorldSpec;

constexpr auto kDeadline = 5s;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

template <typename Pred>
bool eventually(Pred done) {
  const auto deadline = std::chrono::steady_clock::now() + kDeadline;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(1ms);
  }
  return true;
}

// The watchdog's wall clock, moved by hand.
struct FakeClock {
  double t = 100.0;
  std::function<double()> fn() {
    return [this] { return t; };
  }
};

// A rosbridge server as far as the robot can tell: records the ops it receives, publishes.
struct FakeBridge {
  explicit FakeBridge(std::uint16_t port = 0) : server("127.0.0.1", port) {}

  std::string url() const { return "ws://127.0.0.1:" + std::to_string(server.port()) + "/"; }

  void pull() {
    for (Incoming& in : server.drain()) {
      if (in.kind == Incoming::Kind::opened) ++opened;
      if (in.kind == Incoming::Kind::message) ops.push_back(decode_frame(in.text));
    }
  }
  void publish(const std::string& topic, json msg) {
    server.broadcast(encode(Publish{topic, std::move(msg), std::nullopt}));
  }
  void raw(std::string text) { server.broadcast(std::move(text)); }

  template <class Op>
  std::vector<Op> all() const {
    std::vector<Op> out;
    for (const Frame& f : ops)
      if (const Op* op = std::get_if<Op>(&f)) out.push_back(*op);
    return out;
  }
  std::vector<json> published(const std::string& topic) const {
    std::vector<json> out;
    for (const Publish& p : all<Publish>())
      if (p.topic == topic) out.push_back(p.msg);
    return out;
  }

  WebSocketServer server;
  std::vector<Frame> ops;
  int opened = 0;
};

ConnectorConfig fast_config() {
  ConnectorConfig c;
  c.backoff_initial = 0.01;
  c.backoff_max = 0.05;
  return c;
}

RosbridgeRobotSpec spec_for(const std::string& id, FakeClock& clock, std::uint32_t index = 0) {
  RosbridgeRobotSpec s;
  s.index = index;
  s.id = id;
  s.landmarks = {"L1", "L2"};
  s.clock = clock.fn();
  return s;
}

json odometry(double stamp, Pose2 pose, Twist twist = {}, RosVersion ros = RosVersion::ros2) {
  OdometryMessage m;
  m.stamp = stamp;
  m.pose = pose;
  m.twist = twist;
  return encode_odometry(m, ros);
}

Twist twist_of(const json& msg) {
  const Decoded<Twist> t = decode_twist(msg);
  if (const auto* e = std::get_if<DecodeError>(&t)) {
    ADD_FAILURE() << e->reason;
    return {kNaN, kNaN};
  }
  return std::get<Twist>(t);
}

// Polls both ends until the bridge has received the greeting and the zero command the robot
// publishes on each connection.
bool connect(RosbridgeRobot& robot, FakeBridge& bridge, std::size_t commands = 1) {
  return eventually([&] {
    robot.poll();
    bridge.pull();
    return bridge.published(robot.cmd_vel_topic()).size() >= commands;
  });
}

// Publishes odometry and reads until the robot has taken it.
bool feed_odometry(RosbridgeRobot& robot, FakeBridge& bridge, double stamp, Pose2 pose,
                   Twist twist = {}) {
  bridge.publish(robot.odom_topic(), odometry(stamp, pose, twist));
  return eventually([&] {
    robot.read();
    return robot.last_stamp() == stamp;
  });
}

// Writes a command and returns what reached the bridge's cmd_vel topic.
std::optional<json> command_sent(RosbridgeRobot& robot, FakeBridge& bridge, Twist command) {
  bridge.pull();
  const std::size_t before = bridge.published(robot.cmd_vel_topic()).size();
  robot.write(command);
  if (!eventually([&] {
        bridge.pull();
        return bridge.published(robot.cmd_vel_topic()).size() > before;
      }))
    return std::nullopt;
  return bridge.published(robot.cmd_vel_topic()).back();
}

// ------------------------------------------------------------------------------------ greeting

TEST(RosbridgeRobot, GreetingAdvertisesAndSubscribesNamespacedTopicsRos2) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, bridge));
  EXPECT_TRUE(robot.connected());

  const auto advertises = bridge.all<Advertise>();
  ASSERT_EQ(advertises.size(), 2u);
  EXPECT_EQ(advertises[0].topic, "/R1/cmd_vel");
  EXPECT_EQ(advertises[0].type, "geometry_msgs/msg/Twist");
  EXPECT_EQ(advertises[1].topic, "/robocoop/swarm");
  EXPECT_EQ(advertises[1].type, "std_msgs/msg/String");

  const auto subs = bridge.all<Subscribe>();
  ASSERT_EQ(subs.size(), 6u);
  const std::vector<std::pair<std::string, std::string>> expected = {
      {"/R1/odom", "nav_msgs/msg/Odometry"},      {"/R1/scan", "sensor_msgs/msg/LaserScan"},
      {"/R1/compass", "std_msgs/msg/Float64"},    {"/R1/bearing/L1", "std_msgs/msg/Float64"},
      {"/R1/bearing/L2", "std_msgs/msg/Float64"}, {"/robocoop/swarm", "std_msgs/msg/String"}};
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(subs[k].topic, expected[k].first);
    EXPECT_EQ(subs[k].type.value_or(""), expected[k].second);
    EXPECT_EQ(subs[k].throttle_rate, 0);
  }
  EXPECT_EQ(subs.back().queue_length, 0);  // swarm: every message

  // The greeting comes first, then a zero command (the robot is stale until its odometry).
  ASSERT_GE(bridge.ops.size(), 9u);
  EXPECT_TRUE(std::holds_alternative<Publish>(bridge.ops[8]));
  const Twist zero = twist_of(bridge.published("/R1/cmd_vel").front());
  EXPECT_EQ(zero.v, 0.0);
  EXPECT_EQ(zero.w, 0.0);
  EXPECT_TRUE(robot.stale());
  EXPECT_FALSE(robot.has_odometry());
}

TEST(RosbridgeRobot, GreetingRos1TwistStampedWithNamespaceAndAbsoluteTopic) {
  FakeClock clock;
  FakeBridge bridge;
  ConnectorConfig config = fast_config();
  config.ros = RosVersion::ros1;
  config.twist_stamped = true;
  config.ns = "robot_a";
  config.odom = "/odometry/filtered";
  RosbridgeRobot robot(bridge.url(), config, spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, bridge));

  const auto advertises = bridge.all<Advertise>();
  ASSERT_EQ(advertises.size(), 2u);
  EXPECT_EQ(advertises[0].topic, "/robot_a/cmd_vel");
  EXPECT_EQ(advertises[0].type, "geometry_msgs/TwistStamped");
  EXPECT_EQ(advertises[1].type, "std_msgs/String");
  const auto subs = bridge.all<Subscribe>();
  ASSERT_EQ(subs.size(), 6u);
  EXPECT_EQ(subs[0].topic, "/odometry/filtered");
  EXPECT_EQ(subs[0].type.value_or(""), "nav_msgs/Odometry");
  EXPECT_EQ(subs[1].topic, "/robot_a/scan");
  EXPECT_EQ(subs[3].topic, "/robot_a/bearing/L1");
  EXPECT_EQ(subs[3].type.value_or(""), "std_msgs/Float64");

  // Commands are TwistStamped, frame base_link, unstamped (rosbridge stamps them).
  ASSERT_TRUE(feed_odometry(robot, bridge, 1.0, {}));
  const auto sent = command_sent(robot, bridge, {0.25, -0.5});
  ASSERT_TRUE(sent);
  const auto stamped = decode_twist_stamped(*sent);
  ASSERT_TRUE(std::holds_alternative<TwistStampedMessage>(stamped));
  const auto& msg = std::get<TwistStampedMessage>(stamped);
  EXPECT_EQ(msg.frame_id, "base_link");
  EXPECT_FALSE(msg.stamp);
  EXPECT_DOUBLE_EQ(msg.twist.v, 0.25);
  EXPECT_DOUBLE_EQ(msg.twist.w, -0.5);
}

TEST(RosbridgeRobot, RejectsBadSettings) {
  FakeClock clock;
  EXPECT_THROW(RosbridgeRobot("http://x", fast_config(), spec_for("R1", clock)),
               std::invalid_argument);
  ConnectorConfig bad = fast_config();
  bad.timeout = 0.0;
  EXPECT_THROW(RosbridgeRobot("ws://127.0.0.1:1", bad, spec_for("R1", clock)),
               std::invalid_argument);
  RosbridgeRobotSpec spec = spec_for("R1", clock);
  spec.radio.loss = 1.5;
  EXPECT_THROW(RosbridgeRobot("ws://127.0.0.1:1", fast_config(), spec), std::invalid_argument);
  spec = spec_for("R1", clock);
  spec.landmarks = {"L1", "L1"};  // two bearings on one topic
  EXPECT_THROW(RosbridgeRobot("ws://127.0.0.1:1", fast_config(), spec), std::invalid_argument);
}

// -------------------------------------------------------------------------------- measurements

TEST(RosbridgeRobot, ReadingsPublishedByThePeerShowUpInRead) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, bridge));

  const Measurements& before = robot.read();
  EXPECT_EQ(before.odometry.stamp, -1.0);
  EXPECT_FALSE(before.ground_truth);

  bridge.publish("/R1/odom", odometry(2.5, {1.0, 2.0, 0.3}, {0.4, -0.1}));
  RangeScan scan;
  scan.stamp = 2.4;
  scan.angle_min = -1.0;
  scan.angle_increment = 0.5;
  scan.range_max = 4.0;
  scan.ranges = {1.0, 2.0, 4.0, 3.5, 0.5};
  bridge.publish("/R1/scan", encode_laser_scan(scan, RosVersion::ros2));
  bridge.publish("/R1/compass", encode_float64(0.31));
  bridge.publish("/R1/bearing/L2", encode_float64(-0.7));

  bool got_scan = false, got_bearing = false;
  ASSERT_TRUE(eventually([&] {
    const Measurements& m = robot.read();
    if (m.scan_is_new) {
      got_scan = true;
      EXPECT_EQ(m.scan.ranges, scan.ranges);
      EXPECT_DOUBLE_EQ(m.scan.angle_min, -1.0);
      EXPECT_DOUBLE_EQ(m.scan.range_max, 4.0);
    }
    for (const auto& b : m.bearings) {
      EXPECT_EQ(b.landmark, 1u);
      EXPECT_DOUBLE_EQ(b.alpha, -0.7);
      got_bearing = true;
    }
    return got_scan && got_bearing && m.compass;
  }));
  EXPECT_FALSE(robot.stale());
  const Measurements& m = robot.read();
  EXPECT_DOUBLE_EQ(m.time, 2.5);
  EXPECT_DOUBLE_EQ(m.odometry.stamp, 2.5);
  EXPECT_DOUBLE_EQ(m.odometry.u, 0.4);
  EXPECT_DOUBLE_EQ(m.odometry.w, -0.1);
  ASSERT_TRUE(m.ground_truth);
  EXPECT_DOUBLE_EQ(m.ground_truth->x, 1.0);
  EXPECT_DOUBLE_EQ(m.ground_truth->y, 2.0);
  EXPECT_NEAR(m.ground_truth->theta, 0.3, 1e-12);
  EXPECT_DOUBLE_EQ(m.compass.value_or(kNaN), 0.31);  // held
  // Bearings and the scan's newness are per read.
  EXPECT_TRUE(m.bearings.empty());
  EXPECT_FALSE(m.scan_is_new);
  EXPECT_EQ(m.scan.ranges.size(), 5u);  // the last scan stays
  EXPECT_TRUE(robot.take_events().empty());
}

TEST(RosbridgeRobot, KnownMapObstaclesWithinReachOfTheOdometryPose) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobotSpec spec = spec_for("R1", clock);
  WorldSpec world;
  world.obstacles.push_back({"near", Circle{Vec2(3.0, 0.0), 0.5}});  // 2.5 m
  world.obstacles.push_back({"far", Circle{Vec2(6.0, 0.0), 0.5}});   // 5.5 m
  world.obstacles.push_back({"edge", Circle{Vec2(4.3, 0.0), 0.5}});  // 3.8 m
  world.obstacles.push_back(
      {"box", Polygon{{Vec2(-1, -4), Vec2(1, -4), Vec2(1, -3), Vec2(-1, -3)}}});  // 3 m
  spec.world = world;
  spec.sensor_range = 4.0;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec);
  ASSERT_TRUE(connect(robot, bridge));
  EXPECT_TRUE(robot.read().obstacles.empty());  // no pose yet

  ASSERT_TRUE(feed_odometry(robot, bridge, 1.0, {0.0, 0.0, 0.0}));
  EXPECT_EQ(robot.read().obstacles.size(), 3u);
  ASSERT_TRUE(feed_odometry(robot, bridge, 2.0, {10.0, 0.0, 1.0}));
  const auto& obstacles = robot.read().obstacles;
  ASSERT_EQ(obstacles.size(), 1u);
  ASSERT_TRUE(std::holds_alternative<Circle>(obstacles[0]));
  EXPECT_DOUBLE_EQ(std::get<Circle>(obstacles[0]).center.x(), 6.0);
}

// ------------------------------------------------------------------------------------ commands

TEST(RosbridgeRobot, WritePublishesCommandsAndNeverNaN) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, bridge));

  // Stale until the first odometry: zero.
  auto sent = command_sent(robot, bridge, {0.3, 0.2});
  ASSERT_TRUE(sent);
  EXPECT_EQ(twist_of(*sent).v, 0.0);

  ASSERT_TRUE(feed_odometry(robot, bridge, 1.0, {}));
  sent = command_sent(robot, bridge, {0.3, 0.2});
  ASSERT_TRUE(sent);
  EXPECT_DOUBLE_EQ(twist_of(*sent).v, 0.3);
  EXPECT_DOUBLE_EQ(twist_of(*sent).w, 0.2);
  EXPECT_DOUBLE_EQ((*sent)["linear"]["y"].get<double>(), 0.0);

  for (const Twist bad : {Twist{kNaN, 0.2}, Twist{0.1, std::numeric_limits<double>::infinity()}}) {
    sent = command_sent(robot, bridge, bad);
    ASSERT_TRUE(sent);
    EXPECT_EQ(twist_of(*sent).v, 0.0);
    EXPECT_EQ(twist_of(*sent).w, 0.0);
  }
}

// ------------------------------------------------------------------------------------ watchdog

TEST(RosbridgeRobot, WatchdogStopsTheRobotAndResumesOnlyOnFreshOdometry) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, bridge));
  ASSERT_TRUE(feed_odometry(robot, bridge, 5.0, {}));
  EXPECT_FALSE(robot.stale());
  EXPECT_TRUE(robot.take_events().empty());  // the first odometry is no resumption
  auto sent = command_sent(robot, bridge, {0.5, 0.1});
  ASSERT_TRUE(sent);
  EXPECT_DOUBLE_EQ(twist_of(*sent).v, 0.5);

  // Within the timeout: still live.
  clock.t += 0.25;
  robot.read();
  EXPECT_FALSE(robot.stale());

  // Past it: stale, a zero command at once, an event.
  clock.t += 0.1;
  bridge.pull();
  const std::size_t before = bridge.published("/R1/cmd_vel").size();
  robot.read();
  EXPECT_TRUE(robot.stale());
  ASSERT_TRUE(eventually([&] {
    bridge.pull();
    return bridge.published("/R1/cmd_vel").size() > before;
  }));
  EXPECT_EQ(twist_of(bridge.published("/R1/cmd_vel").back()).v, 0.0);
  auto events = robot.take_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "connector_timeout");
  EXPECT_DOUBLE_EQ(events[0].t, 5.0);
  EXPECT_NE(events[0].detail.find("no odometry"), std::string::npos) << events[0].detail;

  // Commands stay zero while stale.
  sent = command_sent(robot, bridge, {0.5, 0.1});
  ASSERT_TRUE(sent);
  EXPECT_EQ(twist_of(*sent).v, 0.0);
  EXPECT_EQ(twist_of(*sent).w, 0.0);

  // A replay of the last odometry is not fresh: still stale.
  bridge.publish("/R1/odom", odometry(5.0, {1.0, 1.0, 0.0}));
  ASSERT_TRUE(eventually([&] {
    robot.read();
    return robot.stats().old_odometry == 1;
  }));
  EXPECT_TRUE(robot.stale());
  EXPECT_DOUBLE_EQ(robot.read().ground_truth->x, 0.0);

  // Fresh odometry: resumed.
  clock.t += 10.0;
  ASSERT_TRUE(feed_odometry(robot, bridge, 5.1, {}));
  EXPECT_FALSE(robot.stale());
  events = robot.take_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "connector_resumed");
  EXPECT_DOUBLE_EQ(events[0].t, 5.1);
  sent = command_sent(robot, bridge, {0.5, 0.1});
  ASSERT_TRUE(sent);
  EXPECT_DOUBLE_EQ(twist_of(*sent).v, 0.5);
  EXPECT_EQ(robot.stats().timeouts, 1u);
  EXPECT_EQ(robot.stats().resumes, 1u);
}

TEST(RosbridgeRobot, LinkDropMakesStaleAndReconnectResendsTheGreeting) {
  FakeClock clock;
  auto bridge = std::make_unique<FakeBridge>();
  const std::uint16_t port = bridge->server.port();
  RosbridgeRobot robot(bridge->url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, *bridge));
  ASSERT_TRUE(feed_odometry(robot, *bridge, 1.0, {}));
  ASSERT_FALSE(robot.stale());

  bridge.reset();  // the server goes away
  ASSERT_TRUE(eventually([&] {
    robot.read();
    return robot.stale();
  }));
  auto events = robot.take_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "connector_timeout");
  EXPECT_NE(events[0].detail.find("link down"), std::string::npos) << events[0].detail;
  robot.write({0.3, 0.0});  // nowhere to go: dropped, never replayed later

  // The server comes back on the same port: the greeting again, then a zero command.
  bridge = std::make_unique<FakeBridge>(port);
  ASSERT_TRUE(connect(robot, *bridge));
  EXPECT_EQ(bridge->all<Advertise>().size(), 2u);
  EXPECT_EQ(bridge->all<Subscribe>().size(), 6u);
  EXPECT_EQ(twist_of(bridge->published("/R1/cmd_vel").front()).v, 0.0);
  EXPECT_GE(robot.stats().link.reconnects, 1u);
  EXPECT_TRUE(robot.stale());
  auto sent = command_sent(robot, *bridge, {0.3, 0.0});
  ASSERT_TRUE(sent);
  EXPECT_EQ(twist_of(*sent).v, 0.0);

  ASSERT_TRUE(feed_odometry(robot, *bridge, 1.2, {}));
  EXPECT_FALSE(robot.stale());
  events = robot.take_events();
  ASSERT_EQ(events.size(), 1u);
  EXPECT_EQ(events[0].kind, "connector_resumed");
  sent = command_sent(robot, *bridge, {0.3, 0.0});
  ASSERT_TRUE(sent);
  EXPECT_DOUBLE_EQ(twist_of(*sent).v, 0.3);
}

TEST(RosbridgeRobot, AStaleRobotRepeatsTheStopEveryTimeout) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, bridge));
  ASSERT_TRUE(feed_odometry(robot, bridge, 5.0, {}));
  ASSERT_TRUE(command_sent(robot, bridge, {0.5, 0.1}));
  clock.t += 0.35;
  robot.poll();
  ASSERT_TRUE(robot.stale());
  // Without any write(), a zero command every timeout: once on going stale, then again.
  for (const std::size_t expected : {2u, 3u, 4u}) {
    ASSERT_TRUE(eventually([&] {
      bridge.pull();
      return bridge.published("/R1/cmd_vel").size() == expected + 1;  // + the stop on connecting
    })) << expected;
    EXPECT_EQ(twist_of(bridge.published("/R1/cmd_vel").back()).v, 0.0);
    clock.t += 0.31;
    robot.poll();
  }
  // Not more often than that: the one the last poll() above sent arrives, then no other.
  ASSERT_TRUE(eventually([&] {
    bridge.pull();
    return bridge.published("/R1/cmd_vel").size() == 6u;
  }));
  robot.poll();
  std::this_thread::sleep_for(50ms);
  bridge.pull();
  EXPECT_EQ(bridge.published("/R1/cmd_vel").size(), 6u);
}

TEST(RosbridgeRobot, CompassAndBearingsFromBeforeAStopAreNotReportedAfterIt) {
  FakeClock clock;
  auto bridge = std::make_unique<FakeBridge>();
  const std::uint16_t port = bridge->server.port();
  RosbridgeRobot robot(bridge->url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, *bridge));
  // Readings, then odometry after them: once the odometry is in, so are they (one connection
  // keeps the order), and nothing has read them yet.
  const auto readings_then_odometry = [&](double compass, double bearing, double stamp) {
    bridge->publish("/R1/compass", encode_float64(compass));
    bridge->publish("/R1/bearing/L1", encode_float64(bearing));
    bridge->publish("/R1/odom", odometry(stamp, {}));
    return eventually([&] {
      robot.poll();
      return robot.last_stamp() == stamp;
    });
  };

  // Stopped by the watchdog: the heading it had is not current any more.
  ASSERT_TRUE(readings_then_odometry(0.3, 0.5, 1.0));
  clock.t += 0.35;
  const Measurements& timed_out = robot.read();
  EXPECT_TRUE(robot.stale());
  EXPECT_FALSE(timed_out.compass);
  EXPECT_TRUE(timed_out.bearings.empty());

  // Resumed, then the link drops: nothing from before the drop is reported after it.
  clock.t += 1.0;
  ASSERT_TRUE(readings_then_odometry(0.4, 0.6, 2.0));
  EXPECT_FALSE(robot.stale());
  bridge.reset();
  ASSERT_TRUE(eventually([&] {
    robot.poll();
    return robot.stale();
  }));
  bridge = std::make_unique<FakeBridge>(port);
  ASSERT_TRUE(connect(robot, *bridge));
  ASSERT_TRUE(feed_odometry(robot, *bridge, 2.1, {}));
  EXPECT_FALSE(robot.stale());
  const Measurements& back = robot.read();
  EXPECT_FALSE(back.compass);
  EXPECT_TRUE(back.bearings.empty());
  // What comes after the link is back is reported.
  bridge->publish("/R1/compass", encode_float64(0.7));
  ASSERT_TRUE(eventually([&] { return robot.read().compass == 0.7; }));
}

// --------------------------------------------------------------------------------------- swarm

SwarmMessage from(std::uint32_t sender, double x, double y) {
  SwarmMessage m;
  m.sender = sender;
  m.stamp = 1.0;
  m.pose = {x, y, 0.0};
  m.radius = 0.2;
  return m;
}

// Reads until the robot has dealt with `count` swarm messages; returns the senders delivered.
std::vector<std::uint32_t> receive(RosbridgeRobot& robot, std::uint64_t count) {
  std::vector<std::uint32_t> senders;
  eventually([&] {
    for (const SwarmMessage& m : robot.read().inbox) senders.push_back(m.sender);
    const RosbridgeRobotStats s = robot.stats();
    return s.swarm_delivered + s.swarm_own + s.swarm_out_of_range + s.swarm_lost >= count;
  });
  return senders;
}

TEST(RosbridgeRobot, SwarmOwnMessagesIgnoredOthersDeliveredWithinRadioRange) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobotSpec spec = spec_for("R1", clock, 3);
  spec.radio.range = 5.0;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec);
  ASSERT_TRUE(connect(robot, bridge));
  ASSERT_TRUE(feed_odometry(robot, bridge, 1.0, {0.0, 0.0, 0.0}));

  for (const SwarmMessage& m :
       {from(3, 1.0, 0.0), from(1, 2.0, 0.0), from(2, 10.0, 0.0), from(4, 0.0, -3.0)})
    bridge.publish("/robocoop/swarm", encode_swarm_message(m));
  EXPECT_EQ(receive(robot, 4), (std::vector<std::uint32_t>{1, 4}));
  const RosbridgeRobotStats s = robot.stats();
  EXPECT_EQ(s.swarm_own, 1u);
  EXPECT_EQ(s.swarm_out_of_range, 1u);
  EXPECT_EQ(s.swarm_delivered, 2u);
  EXPECT_TRUE(robot.read().inbox.empty());  // handed out once

  // broadcast() publishes with this robot's index as the sender.
  SwarmMessage out = from(99, 0.5, 0.5);
  out.satisfaction = 0.25;
  robot.broadcast(out);
  ASSERT_TRUE(eventually([&] {
    bridge.pull();
    return !bridge.published("/robocoop/swarm").empty();
  }));
  const auto decoded = decode_swarm_message(bridge.published("/robocoop/swarm").front());
  ASSERT_TRUE(std::holds_alternative<SwarmMessage>(decoded));
  EXPECT_EQ(std::get<SwarmMessage>(decoded).sender, 3u);
  EXPECT_DOUBLE_EQ(std::get<SwarmMessage>(decoded).satisfaction, 0.25);
}

TEST(RosbridgeRobot, SwarmLossIsDeterministicAndTotalAtOne) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobotSpec all_lost = spec_for("A", clock, 0);
  all_lost.radio.loss = 1.0;
  // Two robots with the same seed and index draw the same losses.
  RosbridgeRobotSpec half = spec_for("B", clock, 5);
  half.radio.loss = 0.5;
  half.radio.seed = 42;
  RosbridgeRobotSpec twin = half;
  twin.id = "C";
  RosbridgeRobot a(bridge.url(), fast_config(), all_lost);
  RosbridgeRobot b(bridge.url(), fast_config(), half);
  RosbridgeRobot c(bridge.url(), fast_config(), twin);
  ASSERT_TRUE(eventually([&] {
    a.poll();
    b.poll();
    c.poll();
    bridge.pull();
    return bridge.all<Subscribe>().size() == 18u;
  }));

  constexpr int kMessages = 40;
  for (int k = 0; k < kMessages; ++k) {
    SwarmMessage m = from(1, 0.0, 0.0);
    m.stamp = k;
    bridge.publish("/robocoop/swarm", encode_swarm_message(m));
  }
  EXPECT_TRUE(receive(a, kMessages).empty());
  EXPECT_EQ(a.stats().swarm_lost, static_cast<std::uint64_t>(kMessages));
  std::vector<double> got_b, got_c;
  eventually([&] {
    for (const SwarmMessage& m : b.read().inbox) got_b.push_back(m.stamp);
    for (const SwarmMessage& m : c.read().inbox) got_c.push_back(m.stamp);
    return b.stats().swarm_delivered + b.stats().swarm_lost == kMessages &&
           c.stats().swarm_delivered + c.stats().swarm_lost == kMessages;
  });
  EXPECT_EQ(got_b, got_c);
  EXPECT_GT(got_b.size(), 5u);
  EXPECT_LT(got_b.size(), 35u);
}

TEST(RosbridgeRobot, AFullInboxDropsTheOldestAndKeepsTheNewest) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobotSpec spec = spec_for("R1", clock);
  spec.max_inbox = 3;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec);
  ASSERT_TRUE(connect(robot, bridge));
  for (int k = 0; k < 10; ++k) {
    SwarmMessage m = from(1, 0.0, 0.0);
    m.stamp = k;
    bridge.publish("/robocoop/swarm", encode_swarm_message(m));
  }
  // poll() takes them in without handing them out.
  ASSERT_TRUE(eventually([&] {
    robot.poll();
    return robot.stats().swarm_delivered == 10u;
  }));
  EXPECT_EQ(robot.stats().swarm_overflow, 7u);
  std::vector<double> stamps;
  for (const SwarmMessage& m : robot.read().inbox) stamps.push_back(m.stamp);
  EXPECT_EQ(stamps, (std::vector<double>{7.0, 8.0, 9.0}));
  EXPECT_TRUE(robot.read().inbox.empty());
}

// ---------------------------------------------------------------------------------- clock jumps

// Publishes odometry at the fake wall clock's time and polls until the robot has dealt with it
// (taken it, or counted it dropped).
bool offer_odometry(RosbridgeRobot& robot, FakeBridge& bridge, double stamp) {
  const RosbridgeRobotStats before = robot.stats();
  bridge.publish(robot.odom_topic(), odometry(stamp, {}));
  return eventually([&] {
    robot.poll();
    const RosbridgeRobotStats s = robot.stats();
    return s.odometry + s.old_odometry + s.future_odometry >
           before.odometry + before.old_odometry + before.future_odometry;
  });
}

TEST(RosbridgeRobot, StrayStampsInterleavedWithARestartedClockDoNotHoldItBack) {
  // A second publisher on odom (a replayed bag, a stray node) sends a message off every clock
  // between each two of the restarted body's: the body's new clock is adopted all the same.
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, bridge));
  ASSERT_TRUE(offer_odometry(robot, bridge, 50.0));
  double stamp = 0.0, stray = 900.0;
  while (robot.stats().clock_resets == 0 && stamp < 2.0) {
    clock.t += 0.02;
    ASSERT_TRUE(offer_odometry(robot, bridge, stamp));
    stamp += 0.02;
    stray += 37.0;  // far from every clock, and from its own last one
    ASSERT_TRUE(offer_odometry(robot, bridge, stray));
  }
  EXPECT_EQ(robot.stats().clock_resets, 1u);
  EXPECT_LT(stamp, 0.5);  // about a timeout after the restart
  EXPECT_NEAR(robot.last_stamp(), stamp - 0.02, 1e-9);
  EXPECT_FALSE(robot.stale());
}

TEST(RosbridgeRobot, ARestartedBodyClockIsAdoptedAfterTheTimeoutAndTheRunClockGoesOn) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, bridge));
  ASSERT_TRUE(offer_odometry(robot, bridge, 50.0));
  clock.t += 0.02;
  ASSERT_TRUE(offer_odometry(robot, bridge, 50.02));
  EXPECT_NEAR(robot.clock(), 50.02, 1e-9);

  // The body restarts its clock from 0: consistent, but within the timeout not yet a new clock.
  for (const double stamp : {0.0, 0.02, 0.04}) {
    clock.t += 0.02;
    ASSERT_TRUE(offer_odometry(robot, bridge, stamp));
  }
  EXPECT_EQ(robot.stats().old_odometry, 3u);
  EXPECT_NEAR(robot.last_stamp(), 50.02, 1e-9);
  EXPECT_FALSE(robot.stale());
  EXPECT_TRUE(robot.take_events().empty());

  // The old clock stopped: stale. The new one has held for the timeout: adopted, and resumed.
  clock.t += 0.32;  // 100.40: 0.38 s since 50.02, 0.36 s since the first stamp of the new clock
  robot.poll();
  EXPECT_TRUE(robot.stale());
  ASSERT_TRUE(offer_odometry(robot, bridge, 0.36));
  EXPECT_FALSE(robot.stale());
  EXPECT_EQ(robot.stats().old_odometry, 3u);
  EXPECT_EQ(robot.stats().clock_resets, 1u);
  EXPECT_NEAR(robot.last_stamp(), 0.36, 1e-9);
  // The run clock: 50.02, the 0.02 s between the last old stamp and the first new one, and
  // the new clock's 0.36 s since.
  EXPECT_NEAR(robot.clock(), 50.40, 1e-9);
  const Measurements& m = robot.read();
  EXPECT_NEAR(m.time, 50.40, 1e-9);
  EXPECT_NEAR(m.odometry.stamp, 50.40, 1e-9);
  const auto events = robot.take_events();
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].kind, "connector_timeout");
  EXPECT_NEAR(events[0].t, 50.02, 1e-9);
  EXPECT_EQ(events[1].kind, "connector_clock_reset");
  EXPECT_NEAR(events[1].t, 50.40, 1e-9);
  EXPECT_NE(events[1].detail.find("50.020"), std::string::npos) << events[1].detail;
  EXPECT_NE(events[1].detail.find("then 0.000"), std::string::npos) << events[1].detail;
  EXPECT_EQ(events[2].kind, "connector_resumed");
  auto sent = command_sent(robot, bridge, {0.5, 0.1});
  ASSERT_TRUE(sent);
  EXPECT_DOUBLE_EQ(twist_of(*sent).v, 0.5);

  // It goes on on the new clock.
  clock.t += 0.02;
  ASSERT_TRUE(offer_odometry(robot, bridge, 0.38));
  EXPECT_NEAR(robot.read().time, 50.42, 1e-9);
  EXPECT_EQ(robot.stats().odometry, 4u);

  // Swarm stamps: the body's clock on the wire, the run clock for the blocks.
  SwarmMessage in = from(1, 0.0, 0.0);
  in.stamp = 0.38;
  bridge.publish("/robocoop/swarm", encode_swarm_message(in));
  std::vector<SwarmMessage> inbox;
  ASSERT_TRUE(eventually([&] {
    for (const SwarmMessage& msg : robot.read().inbox) inbox.push_back(msg);
    return !inbox.empty();
  }));
  EXPECT_NEAR(inbox.front().stamp, 50.42, 1e-9);
  SwarmMessage out = from(0, 0.0, 0.0);
  out.stamp = 50.42;
  robot.broadcast(out);
  ASSERT_TRUE(eventually([&] {
    bridge.pull();
    return !bridge.published("/robocoop/swarm").empty();
  }));
  const auto wire = decode_swarm_message(bridge.published("/robocoop/swarm").front());
  ASSERT_TRUE(std::holds_alternative<SwarmMessage>(wire));
  EXPECT_NEAR(std::get<SwarmMessage>(wire).stamp, 0.38, 1e-9);
}

TEST(RosbridgeRobot, AFutureStampIsDroppedAndCountedAndTheClockGoesOn) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, bridge));
  ASSERT_TRUE(feed_odometry(robot, bridge, 10.0, {}));

  // One message a day ahead (anyone may publish on odom): dropped, the clock unmoved.
  ASSERT_TRUE(offer_odometry(robot, bridge, 10.0 + 86400.0));
  EXPECT_EQ(robot.stats().future_odometry, 1u);
  EXPECT_EQ(robot.last_stamp(), 10.0);
  // The body's own next messages are taken: the robot carries on.
  clock.t += 0.02;
  ASSERT_TRUE(feed_odometry(robot, bridge, 10.02, {1.0, 0.0, 0.0}));
  EXPECT_FALSE(robot.stale());
  EXPECT_DOUBLE_EQ(robot.read().ground_truth->x, 1.0);

  // A forger who keeps publishing a consistent clock of its own, interleaved with the live one
  // for longer than the timeout, never takes it over.
  double stamp = 10.02, forged = 5000.0;
  for (int k = 0; k < 6; ++k) {
    clock.t += 0.1;
    stamp += 0.1;
    forged += 0.1;
    ASSERT_TRUE(offer_odometry(robot, bridge, forged));
    ASSERT_TRUE(offer_odometry(robot, bridge, stamp));
    EXPECT_FALSE(robot.stale());
  }
  EXPECT_EQ(robot.stats().future_odometry, 7u);
  EXPECT_EQ(robot.stats().clock_resets, 0u);
  EXPECT_NEAR(robot.clock(), stamp, 1e-9);

  // A gap of 5 s of wall clock, and the stamps 5 s on: the same clock, which ran meanwhile.
  clock.t += 5.0;
  robot.poll();
  EXPECT_TRUE(robot.stale());
  ASSERT_TRUE(offer_odometry(robot, bridge, stamp + 5.0));
  EXPECT_FALSE(robot.stale());
  EXPECT_NEAR(robot.clock(), stamp + 5.0, 1e-9);
  EXPECT_EQ(robot.stats().future_odometry, 7u);
  const auto events = robot.take_events();
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].kind, "connector_timeout");
  EXPECT_EQ(events[1].kind, "connector_resumed");
}

// --------------------------------------------------------------------------- hostile input

TEST(RosbridgeRobot, MalformedFramesAndMessagesAreCountedAndDropped) {
  FakeClock clock;
  FakeBridge bridge;
  RosbridgeRobot robot(bridge.url(), fast_config(), spec_for("R1", clock));
  ASSERT_TRUE(connect(robot, bridge));
  ASSERT_TRUE(feed_odometry(robot, bridge, 1.0, {1.0, 2.0, 0.3}, {0.2, 0.0}));

  // Not frames.
  bridge.raw("not json");
  bridge.raw("[1, 2]");
  bridge.raw(R"({"op": "publish", "msg": {}})");
  bridge.raw(std::string(100, '['));
  // Frames the robot does not want.
  bridge.raw(R"({"op": "status", "level": "error", "msg": "no such topic"})");
  bridge.publish("/R1/elsewhere", encode_float64(1.0));
  bridge.raw(encode(Subscribe{"/R1/cmd_vel", std::nullopt, 0, 0, {}, {}, {}}));
  // Odometry: wrong shape, a NaN token, a non-finite value, a string stamp.
  bridge.publish("/R1/odom", json{{"x", 1}});
  bridge.raw(R"({"op":"publish","topic":"/R1/odom","msg":{"header":{"stamp":{"sec":9,)"
             R"("nanosec":0},"frame_id":"odom"},"child_frame_id":"base_link","pose":{"pose":)"
             R"({"position":{"x":NaN,"y":0,"z":0},"orientation":{"x":0,"y":0,"z":0,"w":1}}},)"
             R"("twist":{"twist":{"linear":{"x":0,"y":0,"z":0},"angular":{"x":0,"y":0,"z":0}}}}})");
  json inf_odom = odometry(9.0, {5.0, 5.0, 0.0});
  inf_odom["twist"]["twist"]["linear"]["x"] = std::numeric_limits<double>::infinity();
  bridge.publish("/R1/odom", inf_odom);
  json text_stamp = odometry(9.0, {5.0, 5.0, 0.0});
  text_stamp["header"]["stamp"]["sec"] = "nine";
  bridge.publish("/R1/odom", text_stamp);
  // Other readings.
  bridge.publish("/R1/scan", json{{"ranges", "many"}});
  bridge.publish("/R1/compass", json{{"data", "north"}});
  bridge.raw(R"({"op":"publish","topic":"/R1/compass","msg":{"data":Infinity}})");
  bridge.publish("/R1/bearing/L1", json{{"data", nullptr}});
  bridge.publish("/robocoop/swarm", json{{"data", "garbage"}});
  bridge.publish("/robocoop/swarm", json{{"data", 5}});
  // A good reading last: once it is in, everything before it has been dealt with.
  bridge.publish("/R1/compass", encode_float64(0.5));

  ASSERT_TRUE(eventually([&] { return robot.read().compass == 0.5; }));
  const RosbridgeRobotStats s = robot.stats();
  EXPECT_EQ(s.bad_frames, 4u);
  EXPECT_EQ(s.ignored_frames, 3u);
  EXPECT_EQ(s.bad_odometry, 4u);
  EXPECT_EQ(s.bad_scan, 1u);
  EXPECT_EQ(s.bad_compass, 2u);
  EXPECT_EQ(s.bad_bearing, 1u);
  EXPECT_EQ(s.bad_swarm, 2u);
  EXPECT_EQ(s.odometry, 1u);

  // The last good odometry is kept.
  const Measurements& m = robot.read();
  EXPECT_DOUBLE_EQ(m.time, 1.0);
  EXPECT_DOUBLE_EQ(m.odometry.u, 0.2);
  ASSERT_TRUE(m.ground_truth);
  EXPECT_DOUBLE_EQ(m.ground_truth->x, 1.0);
  EXPECT_DOUBLE_EQ(m.ground_truth->y, 2.0);
  EXPECT_TRUE(m.bearings.empty());
  EXPECT_TRUE(m.inbox.empty());
  EXPECT_FALSE(robot.stale());
  EXPECT_TRUE(robot.connected());
}

}  // namespace
