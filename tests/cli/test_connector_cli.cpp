// End to end through the connector (docs/connector.md): `robocoop serve-sim` simulates the
// bodies behind a rosbridge v2 server on loopback, one `robocoop agent` process per robot runs
// its blocks; the robots arrive without collision; a killed agent's robot stops within the
// watchdog's period and, its agent restarted, arrives.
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

#include "robocoop/environment/connectors/rosbridge_protocol.hpp"
#include "robocoop/environment/connectors/websocket_client.hpp"
#include "robocoop/environment/connectors/websocket_server.hpp"

namespace {

namespace fs = std::filesystem;
namespace cn = robocoop::environment::connectors;
using namespace std::chrono_literals;

const std::string kScenario =
    std::string(ROBOCOOP_SOURCE_DIR) + "/experiments/scenarios/connector-swap.yaml";

fs::path scratch(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("robocoop_connector_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A child process running the robocoop binary, its output to a file.
class Process {
 public:
  Process(const std::vector<std::string>& args, fs::path log) : log_(std::move(log)) {
    pid_ = ::fork();
    if (pid_ == 0) {
      std::FILE* out = std::fopen(log_.c_str(), "w");
      if (out) {
        ::dup2(::fileno(out), 1);
        ::dup2(::fileno(out), 2);
      }
      std::vector<char*> argv;
      std::string binary = ROBOCOOP_BINARY;
      argv.push_back(binary.data());
      std::vector<std::string> copy = args;
      for (std::string& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(binary.c_str(), argv.data());
      ::_exit(127);
    }
  }
  ~Process() {
    if (pid_ > 0 && !status_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  // The exit status, waiting at most `limit`; nullopt if it is still running.
  std::optional<int> wait(std::chrono::duration<double> limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (!status_) {
      int raw = 0;
      if (::waitpid(pid_, &raw, WNOHANG) == pid_) {
        status_ = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
        break;
      }
      if (std::chrono::steady_clock::now() > until) break;
      std::this_thread::sleep_for(10ms);
    }
    return status_;
  }
  void kill_hard() {
    ::kill(pid_, SIGKILL);
    wait(5s);
  }
  std::string output() const { return read_file(log_); }

 private:
  fs::path log_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// serve-sim on a free port: the port it printed.
std::uint16_t wait_for_port(const Process& p) {
  const std::regex listening("listening on ws://127\\.0\\.0\\.1:([0-9]+)");
  for (int k = 0; k < 500; ++k) {
    std::smatch m;
    const std::string out = p.output();
    if (std::regex_search(out, m, listening)) return static_cast<std::uint16_t>(std::stoi(m[1]));
    std::this_thread::sleep_for(10ms);
  }
  return 0;
}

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
