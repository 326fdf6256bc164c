// End to end through the connector (docs/connector.md): `robocoop serve-sim` simulates the
// bodies behind a rosbridge v2 server on loopback, one `robocoop agent` process per robot runs
// its blocks; the robots arrive without collision; a killed agent's robot stops within the
// watchdog's period and, its agent restarted, arrives. Against a fake robot of the test's own:
// the agent on an epoch clock, its own watchdog, and a body clock that restarts.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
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
#include "robocoop/environment/connectors/websocket_server.hpp"

namespace {

namespace fs = std::filesystem;
namespace cn = robocoop::environment::connectors;
using namespace std::chrono_literals;

const std::string kScenario =
    std::string(ROBOCOOP_SOURCE_DIR) + "/experiments/scenarios/connector-swap.yaml";

fs::path scratch(const std::string& name) { return process_support::scratch("robocoop_connector_", name); }
using process_support::Process;
using process_support::read_file;
using process_support::wait_for_port;

std::vector<std::string> agent_args(const std::string& id, std::uint16_t port) {
  return {"agent", kScenario, "--id", id, "--connect", "ws://127.0.0.1:" + std::to_string(port)};
}

TEST(Connector, AgentsDriveServeSimRobotsToTheirGoals) {
  Process sim({"serve-sim", kScenario, "--listen", "127.0.0.1:0", "--speed", "3"},
              scratch("sim.log"));
  const std::uint16_t port = wait_for_port(sim);
  ASSERT_NE(port, 0) << sim.output();
  std::vector<std::unique_ptr<Process>> agents;
  const fs::path db = scratch("agents.sqlite");
  fs::remove(db);
  for (const char* id : {"G1", "G2", "G3", "G4"}) {
    std::vector<std::string> args = agent_args(id, port);
    if (std::string(id) == "G2") args.insert(args.end(), {"--db", db.string()});
    agents.push_back(std::make_unique<Process>(args, scratch(std::string(id) + ".log")));
  }
  for (auto& a : agents) {
    const auto status = a->wait(60s);
    ASSERT_TRUE(status.has_value()) << a->output();
    EXPECT_EQ(*status, 0) << a->output();
    EXPECT_NE(a->output().find("goal reached"), std::string::npos) << a->output();
  }
  const auto status = sim.wait(30s);
  ASSERT_TRUE(status.has_value()) << sim.output();
  EXPECT_EQ(*status, 0) << sim.output();
  const std::string out = sim.output();
  EXPECT_NE(out.find("goals 4/4, collisions 0"), std::string::npos) << out;
  // G2 recorded its own run: its poses as its body reported them, and its arrival.
  const auto query = [&](const std::string& sql) {
    const fs::path result = scratch("query.txt");
    const std::string cmd = "sqlite3 " + db.string() + " \"" + sql + "\" > " + result.string();
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::string text = read_file(result);
    while (!text.empty() && text.back() == '\n') text.pop_back();
    return text;
  };
  EXPECT_EQ(query("SELECT status FROM runs"), "done");
  EXPECT_EQ(query("SELECT agent FROM agents"), "G2");
  EXPECT_EQ(query("SELECT value FROM metrics WHERE name = 'goals_reached'"), "1.0");
  EXPECT_EQ(query("SELECT count(*) FROM events WHERE kind = 'goal_reached' AND agent = 'G2'"), "1");
  EXPECT_GT(std::stoi(query("SELECT count(*) FROM poses WHERE agent = 'G2' AND x_ref IS NOT NULL")),
            50);
  // It ends at its goal (within the goal tolerance, 0.1 m): the antipode of its start.
  const double sx = std::stod(query("SELECT x FROM poses ORDER BY t LIMIT 1"));
  const double sy = std::stod(query("SELECT y FROM poses ORDER BY t LIMIT 1"));
  const double ex = std::stod(query("SELECT x FROM poses ORDER BY t DESC LIMIT 1"));
  const double ey = std::stod(query("SELECT y FROM poses ORDER BY t DESC LIMIT 1"));
  EXPECT_NEAR(std::hypot(sx, sy), 3.0, 1e-6);
  EXPECT_LE(std::hypot(ex + sx, ey + sy), 0.1 + 1e-3);
}

std::string subscribe(const std::string& topic) {
  cn::Subscribe s;
  s.topic = topic;
  s.type = cn::ros_type(cn::kOdometryType, cn::RosVersion::ros2);
  return cn::encode(s);
}

// The speed serve-sim reports for robot `id` on its odometry, from a client of our own.
class OdometryWatch {
 public:
  OdometryWatch(std::uint16_t port, const std::string& id)
      : topic_("/" + id + "/odom"),
        client_("ws://127.0.0.1:" + std::to_string(port), {}, {}, {subscribe(topic_)}) {}
  // The latest odometry, waiting up to a second for one.
  std::optional<cn::OdometryMessage> latest() {
    std::optional<cn::OdometryMessage> last;
    const auto until = std::chrono::steady_clock::now() + 1s;
    while (std::chrono::steady_clock::now() < until) {
      for (const cn::Incoming& in : client_.drain()) {
        if (in.kind != cn::Incoming::Kind::message) continue;
        const cn::Frame f = cn::decode_frame(in.text);
        const auto* p = std::get_if<cn::Publish>(&f);
        if (!p || p->topic != topic_) continue;
        const auto o = cn::decode_odometry(p->msg);
        if (const auto* m = std::get_if<cn::OdometryMessage>(&o)) last = *m;
      }
      if (last) return last;
      std::this_thread::sleep_for(5ms);
    }
    return last;
  }

 private:
  std::string topic_;
  cn::WebSocketClient client_;
};

TEST(Connector, AKilledAgentsRobotStopsAndResumesWhenItsAgentIsBack) {
  Process sim({"serve-sim", kScenario, "--listen", "127.0.0.1:0", "--speed", "1"},
              scratch("sim2.log"));
  const std::uint16_t port = wait_for_port(sim);
  ASSERT_NE(port, 0) << sim.output();
  std::vector<std::unique_ptr<Process>> agents;
  for (const char* id : {"G1", "G2", "G3", "G4"})
    agents.push_back(
        std::make_unique<Process>(agent_args(id, port), scratch(std::string(id) + "-2.log")));
  OdometryWatch watch(port, "G1");
  // G1 under way...
  double moving = 0.0;
  for (int k = 0; k < 100 && moving < 0.2; ++k) {
    const auto o = watch.latest();
    if (o) moving = o->twist.v;
  }
  ASSERT_GE(moving, 0.2) << agents[0]->output();
  // ... its agent killed: within the watchdog's 0.3 s (and the wheels' lag) it stands still.
  agents[0]->kill_hard();
  const auto killed = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(700ms);
  const auto stopped = watch.latest();
  ASSERT_TRUE(stopped.has_value());
  EXPECT_LT(std::abs(stopped->twist.v), 0.02)
      << "still moving "
      << std::chrono::duration<double>(std::chrono::steady_clock::now() - killed).count()
      << " s after the kill";
  const auto held = watch.latest();
  ASSERT_TRUE(held.has_value());
  EXPECT_LT(std::hypot(held->pose.x - stopped->pose.x, held->pose.y - stopped->pose.y), 0.01);
  // Restarted, it carries on to its goal.
  Process again(agent_args("G1", port), scratch("G1-again.log"));
  const auto status = again.wait(60s);
  ASSERT_TRUE(status.has_value()) << again.output();
  EXPECT_EQ(*status, 0) << again.output();
  const auto sim_status = sim.wait(30s);
  ASSERT_TRUE(sim_status.has_value()) << sim.output();
  EXPECT_NE(sim.output().find("goals 4/4, collisions 0"), std::string::npos) << sim.output();
}

TEST(Connector, AnAgentOnARealRobotsClockControlsOncePerOdometry) {
  // A stand-in for a real robot's rosbridge_server: odometry stamped in ROS time (seconds since
  // the epoch), one message per control period. The agent must not take the epoch for the end
  // of the scenario's duration, and must command once per odometry, never twice on one stamp.
  cn::WebSocketServer robot("127.0.0.1", 0);
  Process agent(agent_args("G1", robot.port()), scratch("epoch.log"));
  bool subscribed = false;
  int odometry = 0, commands = 0;
  const auto until = std::chrono::steady_clock::now() + 6s;
  double stamp = 1734350000.0;
  auto next = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < until && odometry < 100) {
    for (const cn::Incoming& in : robot.drain()) {
      if (in.kind != cn::Incoming::Kind::message) continue;
      const cn::Frame f = cn::decode_frame(in.text);
      if (const auto* s = std::get_if<cn::Subscribe>(&f)) subscribed |= s->topic == "/G1/odom";
      if (const auto* p = std::get_if<cn::Publish>(&f))
        commands += p->topic == "/G1/cmd_vel" ? 1 : 0;
    }
    if (subscribed && std::chrono::steady_clock::now() >= next) {
      cn::OdometryMessage o;
      o.stamp = stamp;
      o.pose = {3.0, 0.0, 3.14159};  // G1's start on the circle
      cn::Publish p;
      p.topic = "/G1/odom";
      p.msg = cn::encode_odometry(o, cn::RosVersion::ros2);
      for (const cn::ConnectionId c : robot.connections()) robot.send(c, cn::encode(p));
      ++odometry;
      stamp += 0.02;
      next += 20ms;
    }
    std::this_thread::sleep_for(1ms);
  }
  ASSERT_TRUE(subscribed) << agent.output();
  ASSERT_EQ(odometry, 100) << agent.output();
  EXPECT_FALSE(agent.wait(0s).has_value()) << "the agent stopped: " << agent.output();
  EXPECT_EQ(agent.output().find("duration ran out"), std::string::npos) << agent.output();
  // One command per odometry, and the stop on connecting.
  EXPECT_GE(commands, 90) << agent.output();
  EXPECT_LE(commands, odometry + 3) << agent.output();
}

// A stand-in for G1's robot behind its own rosbridge_server, serving one agent: odometry every
// 20 ms of wall clock while `publishing`, stamped by a clock that runs with the wall clock from
// `stamp` (ROS time), from a pose that follows the commands received (a unicycle). The body goes
// on moving by its last command while its odometry is held back, as a real one would.
class FakeRobot {
 public:
  struct Command {
    double at;  // s of wall clock since the start
    double v, w;
  };

  explicit FakeRobot(double stamp) : server_("127.0.0.1", 0) { restart_clock(stamp); }
  std::uint16_t port() const { return server_.port(); }
  double elapsed() const { return seconds(Clock::now() - start_); }
  // From now on the clock reads `stamp`, and runs on.
  void restart_clock(double stamp) {
    base_stamp_ = stamp;
    base_wall_ = elapsed();
  }

  // Serves until `done()` or for `limit`; true if `done()`.
  template <typename Done>
  bool serve(Done done, std::chrono::duration<double> limit) {
    const auto until = Clock::now() + limit;
    for (;;) {
      step();
      if (done()) return true;
      if (Clock::now() >= until) return false;
      std::this_thread::sleep_for(1ms);
    }
  }
  void serve_for(std::chrono::duration<double> d) {
    serve([] { return false; }, d);
  }
  // Serves until a command with |v| above `v` arrives; false after `limit`.
  bool until_moving(double v, std::chrono::duration<double> limit) {
    const std::size_t from = commands.size();
    return serve(
        [&] {
          for (std::size_t k = from; k < commands.size(); ++k)
            if (std::abs(commands[k].v) > v) return true;
          return false;
        },
        limit);
  }

  bool publishing = true;
  bool subscribed = false;
  double first_odometry = -1.0;  // s of wall clock since the start
  double last_odometry = -1.0;   // the latest sent
  std::vector<Command> commands;

 private:
  using Clock = std::chrono::steady_clock;
  static double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

  void step() {
    const double now = elapsed();
    for (const cn::Incoming& in : server_.drain()) {
      if (in.kind != cn::Incoming::Kind::message) continue;
      const cn::Frame f = cn::decode_frame(in.text);
      if (const auto* s = std::get_if<cn::Subscribe>(&f)) subscribed |= s->topic == "/G1/odom";
      const auto* p = std::get_if<cn::Publish>(&f);
      if (!p || p->topic != "/G1/cmd_vel") continue;
      const auto t = cn::decode_twist(p->msg);
      if (const auto* twist = std::get_if<robocoop::behaviours::Twist>(&t))
        commands.push_back({now, twist->v, twist->w});
    }
    const double dt = now - moved_at_;
    moved_at_ = now;
    if (!commands.empty()) {
      pose_.x += commands.back().v * std::cos(pose_.theta) * dt;
      pose_.y += commands.back().v * std::sin(pose_.theta) * dt;
      pose_.theta += commands.back().w * dt;
    }
    if (!publishing || !subscribed || now < next_) return;
    next_ = std::max(next_ + 0.02, now);
    cn::OdometryMessage o;
    o.stamp = base_stamp_ + (now - base_wall_);
    o.pose = pose_;
    o.twist = commands.empty() ? robocoop::behaviours::Twist{}
                               : robocoop::behaviours::Twist{commands.back().v, commands.back().w};
    cn::Publish msg;
    msg.topic = "/G1/odom";
    msg.msg = cn::encode_odometry(o, cn::RosVersion::ros2);
    const std::string text = cn::encode(msg);
    for (const cn::ConnectionId c : server_.connections()) server_.send(c, text);
    if (first_odometry < 0.0) first_odometry = now;
    last_odometry = now;
  }

  cn::WebSocketServer server_;
  Clock::time_point start_ = Clock::now();
  double base_stamp_ = 0.0, base_wall_ = 0.0;
  double next_ = 0.0, moved_at_ = 0.0;
  robocoop::behaviours::Pose2 pose_{3.0, 0.0, 3.14159};  // G1's start on the circle
};

// What sqlite3 prints for `sql` on `db`.
std::string query(const fs::path& db, const std::string& sql) {
  const fs::path result = scratch("query-" + db.filename().string() + ".txt");
  const std::string cmd = "sqlite3 " + db.string() + " \"" + sql + "\" > " + result.string();
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  std::string text = read_file(result);
  while (!text.empty() && text.back() == '\n') text.pop_back();
  return text;
}

TEST(Connector, TheAgentsOwnWatchdogStopsItsRobotWhenOdometryStopsOnAnOpenLink) {
  // No serve-sim: the link stays open, the body's odometry stops for 1 s mid-run, and only the
  // agent's watchdog (timeout 0.3 s) can stop the robot. A 4 s run, then the events it recorded.
  FakeRobot robot(1734350000.0);
  const fs::path db = scratch("watchdog.sqlite");
  fs::remove(db);
  std::vector<std::string> args = agent_args("G1", robot.port());
  args.insert(args.end(), {"--db", db.string(), "--set", "duration=4"});
  Process agent(args, scratch("watchdog.log"));
  ASSERT_TRUE(robot.until_moving(0.05, 3s)) << agent.output();

  robot.publishing = false;
  const double stopped = robot.last_odometry;
  const std::size_t from = robot.commands.size();
  robot.serve_for(1s);
  // The first zero command within the timeout, with a margin for the scheduler; nothing but
  // zero after it, repeated while the odometry is away.
  std::size_t first_zero = robot.commands.size();
  for (std::size_t k = from; k < robot.commands.size() && first_zero == robot.commands.size(); ++k)
    if (robot.commands[k].v == 0.0 && robot.commands[k].w == 0.0) first_zero = k;
  ASSERT_LT(first_zero, robot.commands.size()) << "no zero command: " << agent.output();
  EXPECT_LE(robot.commands[first_zero].at - stopped, 0.3 + 0.2) << agent.output();
  for (std::size_t k = first_zero; k < robot.commands.size(); ++k) {
    EXPECT_EQ(robot.commands[k].v, 0.0) << k;
    EXPECT_EQ(robot.commands[k].w, 0.0) << k;
  }
  EXPECT_GE(robot.commands.size() - first_zero, 2u) << "the stop is not repeated";

  // The odometry back (its clock ran on meanwhile): the robot commanded again.
  robot.publishing = true;
  EXPECT_TRUE(robot.until_moving(0.05, 1.5s)) << agent.output();
  ASSERT_TRUE(robot.serve([&] { return agent.wait(0s).has_value(); }, 5s)) << agent.output();
  EXPECT_EQ(agent.wait(0s), 1) << agent.output();  // the duration ran out
  EXPECT_NE(agent.output().find("duration ran out"), std::string::npos) << agent.output();
  EXPECT_EQ(query(db,
                  "SELECT count(*) FROM events WHERE kind = 'connector_timeout' AND "
                  "agent = 'G1' AND detail LIKE 'no odometry%'"),
            "1");
  EXPECT_EQ(query(db, "SELECT count(*) FROM events WHERE kind = 'connector_resumed'"), "1");
}

TEST(Connector, AnAgentCarriesOnWhenItsRobotsClockRestarts) {
  // The body's clock restarts from 0 mid-run (a rebooted robot, a restarted bag): the agent
  // takes it for a new clock after the timeout and commands again, its run clock going on
  // (poses never back in time) and still counting the 4 s duration.
  FakeRobot robot(1734350000.0);
  const fs::path db = scratch("restart.sqlite");
  fs::remove(db);
  std::vector<std::string> args = agent_args("G1", robot.port());
  args.insert(args.end(), {"--db", db.string(), "--set", "duration=4"});
  Process agent(args, scratch("restart.log"));
  ASSERT_TRUE(robot.until_moving(0.05, 3s)) << agent.output();
  robot.restart_clock(0.0);
  const std::size_t from = robot.commands.size();
  // Stopped (the old clock stopped), then moving again on the new one.
  ASSERT_TRUE(robot.serve(
      [&] {
        return robot.commands.size() > from && robot.commands.back().v == 0.0 &&
               robot.commands.back().w == 0.0;
      },
      1s))
      << agent.output();
  EXPECT_TRUE(robot.until_moving(0.05, 2s)) << agent.output();
  ASSERT_TRUE(robot.serve([&] { return agent.wait(0s).has_value(); }, 5s)) << agent.output();
  EXPECT_EQ(agent.wait(0s), 1) << agent.output();
  const std::string out = agent.output();
  EXPECT_NE(out.find("connector_clock_reset"), std::string::npos) << out;
  EXPECT_NE(out.find("duration ran out"), std::string::npos) << out;
  // 4 s of run clock from the first stamp: about 4 s of wall clock, the restart included.
  const double run = robot.elapsed() - robot.first_odometry;
  EXPECT_GT(run, 3.9) << out;
  EXPECT_LT(run, 6.0) << out;  // and the agent's shutdown, on a busy machine
  EXPECT_EQ(query(db, "SELECT count(*) FROM events WHERE kind = 'connector_clock_reset'"), "1");
  EXPECT_EQ(query(db,
                  "SELECT count(*) FROM poses a JOIN poses b ON b.rowid = a.rowid + 1 "
                  "WHERE b.t < a.t"),
            "0");
  EXPECT_GT(std::stoi(query(db, "SELECT count(*) FROM poses")), 20);
}

TEST(Connector, BadArgumentsAreRefusedWithStatusTwo) {
  Process bad_id(agent_args("nobody", 9), scratch("bad-id.log"));
  EXPECT_EQ(bad_id.wait(20s), 2);
  EXPECT_NE(bad_id.output().find("error: no robot 'nobody'"), std::string::npos) << bad_id.output();
  Process bad_url({"agent", kScenario, "--id", "G1", "--connect", "http://x"},
                  scratch("bad-url.log"));
  EXPECT_EQ(bad_url.wait(20s), 2);
  EXPECT_NE(bad_url.output().find("--connect:1:1: error:"), std::string::npos) << bad_url.output();
  Process bad_listen({"serve-sim", kScenario, "--listen", "nowhere"}, scratch("bad-listen.log"));
  EXPECT_EQ(bad_listen.wait(20s), 2);
  // Odometry every 2 s of wall clock: every agent's watchdog (0.3 s) would stop its robot.
  Process too_slow({"serve-sim", kScenario, "--listen", "127.0.0.1:0", "--speed", "0.01"},
                   scratch("too-slow.log"));
  EXPECT_EQ(too_slow.wait(20s), 2);
  EXPECT_NE(too_slow.output().find("--speed:1:1: error:"), std::string::npos) << too_slow.output();
  EXPECT_NE(bad_listen.output().find("--listen:1:1: error:"), std::string::npos)
      << bad_listen.output();
}

}  // namespace
