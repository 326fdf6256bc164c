// `robocoop serve-sim` on its own, through a rosbridge client of our own (docs/connector.md):
// a robot's measured topics are the simulation's alone, a body times its commands out in
// simulated time, a --speed too fast for that timeout is refused, and the server carries the
// largest frame any robot's connector allows.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "process_support.hpp"
#include "robocoop/environment/connectors/rosbridge_protocol.hpp"
#include "robocoop/environment/connectors/websocket_client.hpp"

namespace {

namespace fs = std::filesystem;
namespace cn = robocoop::environment::connectors;
using namespace std::chrono_literals;

const std::string kScenario =
    std::string(ROBOCOOP_SOURCE_DIR) + "/experiments/scenarios/connector-swap.yaml";

fs::path scratch(const std::string& name) {
  return process_support::scratch("robocoop_serve_sim_", name);
}
using process_support::Process;
using process_support::read_file;
using process_support::wait_for_port;

std::string subscribe(const std::string& topic, std::optional<std::string> type = std::nullopt) {
  cn::Subscribe s;
  s.topic = topic;
  s.type = std::move(type);
  return cn::encode(s);
}

std::string publish(const std::string& topic, nlohmann::json msg,
                    std::optional<std::string> id = std::nullopt) {
  return cn::encode(cn::Publish{topic, std::move(msg), std::move(id)});
}

const std::string kOdomType = cn::ros_type(cn::kOdometryType, cn::RosVersion::ros2);

// A rosbridge client of serve-sim, and what it has received.
struct Client {
  cn::WebSocketClient ws;
  std::vector<cn::Frame> got;
  std::size_t closed = 0;

  Client(std::uint16_t port, std::vector<std::string> greeting)
      : ws("ws://127.0.0.1:" + std::to_string(port), {}, {}, std::move(greeting)) {}

  void pull() {
    for (const cn::Incoming& in : ws.drain()) {
      if (in.kind == cn::Incoming::Kind::closed) ++closed;
      if (in.kind == cn::Incoming::Kind::message) got.push_back(cn::decode_frame(in.text));
    }
  }
  // Pulls until `done` holds or `limit` passes.
  template <typename Pred>
  bool until(Pred done, std::chrono::duration<double> limit = 10s) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    for (;;) {
      pull();
      if (done()) return true;
      if (std::chrono::steady_clock::now() > deadline) return false;
      std::this_thread::sleep_for(2ms);
    }
  }
  std::vector<cn::OdometryMessage> odometry(const std::string& topic) const {
    std::vector<cn::OdometryMessage> out;
    for (const cn::Frame& f : got) {
      const auto* p = std::get_if<cn::Publish>(&f);
      if (!p || p->topic != topic) continue;
      const auto o = cn::decode_odometry(p->msg);
      if (const auto* m = std::get_if<cn::OdometryMessage>(&o)) out.push_back(*m);
    }
    return out;
  }
  // The status ops received (decoded as unsupported ops: op and id only).
  std::vector<cn::UnsupportedOp> statuses() const {
    std::vector<cn::UnsupportedOp> out;
    for (const cn::Frame& f : got) {
      const auto* op = std::get_if<cn::UnsupportedOp>(&f);
      if (op && op->op == "status") out.push_back(*op);
    }
    return out;
  }
  std::size_t count(const std::string& topic) const {
    std::size_t n = 0;
    for (const cn::Frame& f : got) {
      const auto* p = std::get_if<cn::Publish>(&f);
      n += p && p->topic == topic;
    }
    return n;
  }
};

TEST(ServeSim, AClientCannotPublishARobotsOdometry) {
  Process sim({"serve-sim", kScenario, "--listen", "127.0.0.1:0", "--speed", "1"},
              scratch("spoof.log"));
  const std::uint16_t port = wait_for_port(sim);
  ASSERT_NE(port, 0) << sim.output();
  Client c(port, {subscribe("/G1/odom", kOdomType)});
  ASSERT_TRUE(c.until([&] { return !c.odometry("/G1/odom").empty(); })) << sim.output();
  cn::OdometryMessage fake;
  fake.stamp = 1e6;  // far in the future: it would freeze G1's agent (docs/connector.md)
  fake.pose = {-3.0, 0.0, 0.0};
  c.ws.send(cn::encode(cn::Advertise{"/G1/odom", kOdomType, std::string("adv")}));
  c.ws.send(publish("/G1/odom", cn::encode_odometry(fake, cn::RosVersion::ros2), "spoof"));
  ASSERT_TRUE(c.until([&] { return c.statuses().size() == 2; })) << sim.output();
  EXPECT_EQ(c.statuses()[0].id, "adv");
  EXPECT_EQ(c.statuses()[1].id, "spoof");
  // A subscriber of its own topic would get its message back: the odometry it has is serve-sim's.
  const std::size_t before = c.count("/G1/odom");
  ASSERT_TRUE(c.until([&] { return c.count("/G1/odom") >= before + 10; }));
  for (const cn::OdometryMessage& o : c.odometry("/G1/odom")) EXPECT_LT(o.stamp, 1e5);
  EXPECT_EQ(c.closed, 0u);
}

TEST(ServeSim, ASilentAgentsRobotStopsWithinTheTimeoutOfSimulatedTime) {
  // At --speed 5 the connector's 0.3 s timeout is 0.06 s of wall clock. Timed in wall clock,
  // one command would drive the robot for 1.5 s of the world's time.
  Process sim({"serve-sim", kScenario, "--listen", "127.0.0.1:0", "--speed", "5"},
              scratch("silent.log"));
  const std::uint16_t port = wait_for_port(sim);
  ASSERT_NE(port, 0) << sim.output();
  Client c(port, {subscribe("/G1/odom", kOdomType)});
  ASSERT_TRUE(c.until([&] { return !c.odometry("/G1/odom").empty(); })) << sim.output();
  const cn::OdometryMessage start = c.odometry("/G1/odom").back();
  c.ws.send(publish("/G1/cmd_vel", cn::encode_twist({0.2, 0.0})));  // once, and then silence
  ASSERT_TRUE(c.until([&] { return c.odometry("/G1/odom").back().stamp > start.stamp + 3.0; }))
      << sim.output();
  const std::vector<cn::OdometryMessage> all = c.odometry("/G1/odom");
  double fastest = 0.0;
  for (const cn::OdometryMessage& o : all) fastest = std::max(fastest, o.twist.v);
  const cn::OdometryMessage& end = all.back();
  const double gone = std::hypot(end.pose.x - start.pose.x, end.pose.y - start.pose.y);
  EXPECT_GT(fastest, 0.01) << "the command was not obeyed";
  // 0.2 m/s for 0.3 s, and the wheels' lag: a few cm.
  EXPECT_LT(gone, 0.12) << "fastest " << fastest;
  EXPECT_LT(std::abs(end.twist.v), 0.01);
}

TEST(ServeSim, AHugeCommandDrivesABodyNoFasterThanItsLimits) {
  // Finite but absurd: a body goes at its limits (v_max 0.5 m/s, w_max 1.5 rad/s), not off the
  // world.
  Process sim({"serve-sim", kScenario, "--listen", "127.0.0.1:0", "--speed", "5"},
              scratch("huge.log"));
  const std::uint16_t port = wait_for_port(sim);
  ASSERT_NE(port, 0) << sim.output();
  Client c(port, {subscribe("/G1/odom", kOdomType)});
  ASSERT_TRUE(c.until([&] { return !c.odometry("/G1/odom").empty(); })) << sim.output();
  const cn::OdometryMessage start = c.odometry("/G1/odom").back();
  // Every 20 ms of wall clock (0.1 s of the world's), for 2 s of the world's time.
  ASSERT_TRUE(c.until([&] {
    c.ws.send(publish("/G1/cmd_vel",
                      nlohmann::json{{"linear", {{"x", 1e300}, {"y", 0.0}, {"z", 0.0}}},
                                     {"angular", {{"x", 0.0}, {"y", 0.0}, {"z", -1e300}}}}));
    std::this_thread::sleep_for(18ms);
    return c.odometry("/G1/odom").back().stamp > start.stamp + 2.0;
  })) << sim.output();
  double fastest = 0.0, turn = 0.0;
  for (const cn::OdometryMessage& o : c.odometry("/G1/odom")) {
    ASSERT_TRUE(std::isfinite(o.pose.x) && std::isfinite(o.pose.y)) << o.stamp;
    fastest = std::max(fastest, o.twist.v);
    turn = std::max(turn, std::abs(o.twist.w));
  }
  const cn::OdometryMessage end = c.odometry("/G1/odom").back();
  EXPECT_GT(fastest, 0.3) << "the command was not obeyed";
  EXPECT_LT(fastest, 0.5 * 1.1);  // the odometry's noise
  EXPECT_LT(turn, 1.5 * 1.1);
  EXPECT_LT(std::hypot(end.pose.x - start.pose.x, end.pose.y - start.pose.y),
            0.5 * (end.stamp - start.stamp) + 0.05);
}

TEST(ServeSim, ASpeedTooFastForTheCommandTimeoutIsRefused) {
  // 0.3 s of simulated time at --speed 20: an agent answering 14 ms late stops its robot.
  Process fast({"serve-sim", kScenario, "--listen", "127.0.0.1:0", "--speed", "20"},
               scratch("too-fast.log"));
  EXPECT_EQ(fast.wait(20s), 2);
  EXPECT_NE(fast.output().find("--speed:1:1: error:"), std::string::npos) << fast.output();
}

TEST(ServeSim, TheServerCarriesTheLargestFrameAnyRobotAllows) {
  const fs::path scenario = scratch("two-families.yaml");
  std::ofstream(scenario) << R"(robocoop: 1
name: two-families
duration: 600
stop_when: duration
families:
  A_small:
    radius: 0.2
    connector: { max_frame_bytes: 4096 }
  B_big:
    radius: 0.2
    connector: { max_frame_bytes: 65536 }
agents:
  - { id: S1, family: A_small, pose: [0, 0, 0] }
  - { id: B1, family: B_big, pose: [2, 0, 0] }
)";
  Process sim({"serve-sim", scenario.string(), "--listen", "127.0.0.1:0"},
              scratch("two-families.log"));
  const std::uint16_t port = wait_for_port(sim);
  ASSERT_NE(port, 0) << sim.output();
  Client c(port, {subscribe("/robocoop/swarm"), subscribe("/B1/odom")});
  ASSERT_TRUE(c.until([&] { return c.count("/B1/odom") > 0; })) << sim.output();
  // 10 KB: over the first family's limit, within the second's.
  c.ws.send(publish("/robocoop/swarm", {{"data", std::string(10000, 'x')}}));
  ASSERT_TRUE(c.until([&] { return c.count("/robocoop/swarm") == 1 || c.closed > 0; }));
  EXPECT_EQ(c.count("/robocoop/swarm"), 1u);
  EXPECT_EQ(c.closed, 0u);
}

}  // namespace
