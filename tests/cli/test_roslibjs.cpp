// Interop with the standard rosbridge client (DESIGN.md §10): roslibjs, in Node.js, drives a
// `robocoop serve-sim` robot. tests/cli/roslibjs/drive_robot.mjs subscribes to the robot's
// odometry, publishes cmd_vel (v = 0.3 m/s, w = 0.5 rad/s for 1.5 s, then zero for 1 s), and
// prints what it saw; the robot must have moved as commanded, and stopped.
//
// Needs node and roslib, installed by scripts/roslibjs-setup.sh into <build dir>/roslibjs (or
// the folder $ROBOCOOP_ROSLIBJS_DIR names); without them the test is skipped.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

// One robot, no goal: nothing ends the run before its duration, which outlasts the test.
const char* const kScenario = R"(robocoop: 1
name: roslibjs-drive
seed: 1
duration: 30
stop_when: duration
world:
  bounds: { min: [-5, -5], max: [5, 5] }
families:
  Robot:
    radius: 0.2
    limits: { v_max: 0.5, w_max: 1.5, a_max: 0.5, dw_max: 3.0 }
    connector: { ros: ros2, timeout: 0.3 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";

constexpr double kV = 0.3;      // m/s, commanded
constexpr double kW = 0.5;      // rad/s, commanded
constexpr double kDrive = 1.5;  // s of that command
constexpr double kStop = 1.0;   // s of zero command after it

std::string read_file(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// An executable on PATH, or nothing.
std::optional<fs::path> find_on_path(const std::string& name) {
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    if (dir.empty()) continue;
    const fs::path candidate = fs::path(dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0 && !fs::is_directory(candidate)) return candidate;
  }
  return std::nullopt;
}

fs::path roslibjs_dir() {
  if (const char* d = std::getenv("ROBOCOOP_ROSLIBJS_DIR"); d && *d) return d;
  return fs::path(ROBOCOOP_BINARY).parent_path() / "roslibjs";
}

// A scratch folder of this process's, removed when the test passed (kept for a look otherwise).
class Scratch {
 public:
  Scratch()
      : dir_(fs::temp_directory_path() / ("robocoop_roslibjs_" + std::to_string(::getpid()))) {
    fs::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ec;
    if (!::testing::Test::HasFailure()) fs::remove_all(dir_, ec);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
  fs::path operator/(const std::string& name) const { return dir_ / name; }

 private:
  fs::path dir_;
};

// A child process in a process group of its own, stdout and stderr to a file; killed, with its
// group, if still running when destroyed.
class Process {
 public:
  Process(const fs::path& program, const std::vector<std::string>& args, fs::path log)
      : log_(std::move(log)) {
    std::vector<std::string> strings{program.string()};
    strings.insert(strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (std::string& s : strings) argv.push_back(s.data());
    argv.push_back(nullptr);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const int out = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (out >= 0) {
        ::dup2(out, 1);
        ::dup2(out, 2);
      }
      const int in = ::open("/dev/null", O_RDONLY);
      if (in >= 0) ::dup2(in, 0);
      ::execv(argv[0], argv.data());
      ::_exit(127);
    }
    if (pid_ > 0) ::setpgid(pid_, pid_);  // either side may win the race; both set the same
  }
  ~Process() {
    if (pid_ > 0 && !status_) {
      ::kill(-pid_, SIGKILL);
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  bool started() const { return pid_ > 0; }

  // The exit status, waiting at most `limit`; nullopt if it is still running.
  std::optional<int> wait(std::chrono::duration<double> limit) {
    const auto until = Clock::now() + limit;
    while (!status_ && pid_ > 0) {
      int raw = 0;
      if (::waitpid(pid_, &raw, WNOHANG) == pid_) {
        status_ = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
        break;
      }
      if (Clock::now() > until) break;
      std::this_thread::sleep_for(10ms);
    }
    return status_;
  }
  std::string output() const { return read_file(log_); }

 private:
  fs::path log_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

// The port serve-sim printed it listens on; 0 if it did not within `limit` (or exited).
std::uint16_t wait_for_port(Process& p, std::chrono::duration<double> limit) {
  const std::string prefix = "listening on ws://127.0.0.1:";
  const auto until = Clock::now() + limit;
  while (Clock::now() < until) {
    const std::string out = p.output();
    const std::size_t at = out.find(prefix);
    const std::size_t end = out.find('\n', at);
    if (at != std::string::npos && end != std::string::npos) {
      const std::string digits = out.substr(at + prefix.size(), end - at - prefix.size());
      const long port = std::strtol(digits.c_str(), nullptr, 10);
      return port > 0 && port <= 65535 ? static_cast<std::uint16_t>(port) : 0;
    }
    if (p.wait(0s)) return 0;
    std::this_thread::sleep_for(10ms);
  }
  return 0;
}

// The script's JSON lines, by event (the last of each); other lines are ignored.
std::map<std::string, nlohmann::json> events(const std::string& output) {
  std::map<std::string, nlohmann::json> out;
  std::istringstream lines(output);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty() || line.front() != '{') continue;
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_object() && j.contains("event") && j["event"].is_string())
      out[j["event"].get<std::string>()] = j;
  }
  return out;
}

double num(const nlohmann::json& event, const char* key) {
  const auto it = event.find(key);
  return it != event.end() && it->is_number() ? it->get<double>() : std::nan("");
}

TEST(Roslibjs, DrivesAServeSimRobotThroughRosbridge) {
  const auto node = find_on_path("node");
  if (!node)
    GTEST_SKIP() << "node (Node.js >= 20) not on PATH; install it, then run "
                    "scripts/roslibjs-setup.sh "
                 << roslibjs_dir().string();
  const fs::path lib = roslibjs_dir();
  if (!fs::exists(lib / "node_modules" / "roslib" / "package.json"))
    GTEST_SKIP() << "roslib is not installed in " << lib.string()
                 << ": run scripts/roslibjs-setup.sh " << lib.string()
                 << " (or set ROBOCOOP_ROSLIBJS_DIR to where it is)";
  const fs::path script =
      fs::path(ROBOCOOP_SOURCE_DIR) / "tests" / "cli" / "roslibjs" / "drive_robot.mjs";
  ASSERT_TRUE(fs::exists(script)) << script;

  Scratch scratch;
  const fs::path scenario = scratch / "roslibjs-drive.yaml";
  std::ofstream(scenario) << kScenario;

  Process sim(ROBOCOOP_BINARY,
              {"serve-sim", scenario.string(), "--listen", "127.0.0.1:0", "--speed", "1"},
              scratch / "sim.log");
  ASSERT_TRUE(sim.started());
  const std::uint16_t port = wait_for_port(sim, 10s);
  ASSERT_NE(port, 0) << sim.output();

  const auto number = [](double x) {
    std::ostringstream s;
    s << x;
    return s.str();
  };
  Process client(*node,
                 {script.string(), "ws://127.0.0.1:" + std::to_string(port), "--roslib",
                  lib.string(), "--robot", "R1", "--v", number(kV), "--w", number(kW), "--drive",
                  number(kDrive), "--stop", number(kStop), "--timeout", "15"},
                 scratch / "client.log");
  ASSERT_TRUE(client.started());
  const auto status = client.wait(20s);
  const std::string out = client.output();
  ASSERT_TRUE(status.has_value()) << "the roslibjs client hung:\n" << out;
  ASSERT_EQ(*status, 0) << out << "\nserve-sim:\n" << sim.output();
  ASSERT_FALSE(sim.wait(0s).has_value()) << "serve-sim ended early:\n" << sim.output();

  const auto seen = events(out);
  for (const char* e : {"connected", "first", "driven", "final"})
    ASSERT_TRUE(seen.count(e)) << "no '" << e << "' line in:\n" << out;
  const nlohmann::json& first = seen.at("first");
  const nlohmann::json& driven = seen.at("driven");
  const nlohmann::json& last = seen.at("final");

  // It starts where the scenario puts it, standing still.
  EXPECT_NEAR(num(first, "x"), 0.0, 0.05) << out;
  EXPECT_NEAR(num(first, "y"), 0.0, 0.05) << out;
  EXPECT_NEAR(num(first, "theta"), 0.0, 0.05) << out;

  // Under the command it moved forward and turned left: along an arc of curvature w / v from
  // a heading of 0, x and y grow and the heading is w t, less what the acceleration limits
  // (a_max 0.5: 0.6 s to reach 0.3 m/s) and the link's latency take off.
  const double t = num(driven, "elapsed");
  EXPECT_NEAR(t, kDrive, 0.5) << out;
  const double dx = num(driven, "x") - num(first, "x");
  const double dy = num(driven, "y") - num(first, "y");
  const double turned = num(driven, "theta") - num(first, "theta");
  EXPECT_GT(std::hypot(dx, dy), 0.2) << out;
  EXPECT_LT(std::hypot(dx, dy), kV * t + 0.05) << out;
  EXPECT_GT(dx, 0.15) << out;
  EXPECT_GT(dy, 0.02) << out;  // left of its initial heading
  EXPECT_GT(turned, 0.5 * kW * t) << out;
  EXPECT_LT(turned, kW * t + 0.1) << out;
  // The direction of travel is about half the heading turned, as on a circular arc.
  EXPECT_NEAR(std::atan2(dy, dx), 0.5 * turned, 0.2) << out;

  // Its odometry reported the commanded speeds.
  EXPECT_NEAR(num(driven, "v"), kV, 0.05) << out;
  EXPECT_NEAR(num(driven, "w"), kW, 0.1) << out;
  EXPECT_GT(num(last, "max_v"), 0.9 * kV) << out;
  EXPECT_LT(num(last, "max_v"), kV + 0.05) << out;

  // After the zero command it stopped: no speed, and little way gone since (braking from
  // 0.3 m/s at 0.5 m/s^2 takes 0.09 m).
  EXPECT_LT(std::abs(num(last, "v")), 0.02) << out;
  EXPECT_LT(std::abs(num(last, "w")), 0.05) << out;
  EXPECT_LT(std::hypot(num(last, "x") - num(driven, "x"), num(last, "y") - num(driven, "y")), 0.15)
      << out;
  EXPECT_GT(num(last, "messages"), 20) << out;  // odometry kept coming at the control rate
}

}  // namespace
