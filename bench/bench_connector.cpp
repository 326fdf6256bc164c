// The connector's costs through a real `robocoop serve-sim` on loopback (docs/connector.md):
//  - CommandToOdometry/speed:X: a cmd_vel published, until the first odometry that shows the
//    body obeying it, serve-sim at --speed X (a control step every 20 / X ms of wall clock; the
//    wheels' motors almost instantaneous). p50_us and p99_us over every sample.
//  - RoundTrip: a message published on the swarm topic, until the broker's copy comes back to
//    the same client (transport, broker and decoding only).
//  - MessagesPerSecond: one connection publishing on the swarm topic and receiving every copy
//    back: messages per second each way.
// docs/PERFORMANCE.md has the figures and the command.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <variant>
#include <vector>

#include "robocoop/environment/connectors/rosbridge_protocol.hpp"
#include "robocoop/environment/connectors/websocket_client.hpp"

namespace {

namespace cn = robocoop::environment::connectors;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

constexpr const char* kScenario = R"(robocoop: 1
name: connector-bench
duration: 600
stop_when: duration
families:
  Robot:
    radius: 0.2
    wheels: { motor_time_constant: 0.001, loop_time_constant: 0.001 }
    connector: { timeout: 5.0 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";

// serve-sim in a child process, for the benchmark's life.
class ServeSim {
 public:
  explicit ServeSim(double speed) {
    const std::string dir = "/tmp/robocoop_bench_connector_" + std::to_string(::getpid());
    std::system(("mkdir -p " + dir).c_str());
    scenario_ = dir + "/bench.yaml";
    static int instances = 0;
    log_ = dir + "/serve-sim-" + std::to_string(++instances) + ".log";
    std::ofstream(scenario_) << kScenario;
    pid_ = ::fork();
    if (pid_ == 0) {
      std::FILE* out = std::fopen(log_.c_str(), "w");
      if (out) ::dup2(::fileno(out), 1);
      const std::string speed_text = std::to_string(speed);
      ::execl(ROBOCOOP_BINARY, ROBOCOOP_BINARY, "serve-sim", scenario_.c_str(), "--listen",
              "127.0.0.1:0", "--speed", speed_text.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    const std::regex listening("listening on ws://127\\.0\\.0\\.1:([0-9]+)");
    for (int k = 0; k < 1000 && port_ == 0; ++k) {
      std::ifstream in(log_);
      std::stringstream s;
      s << in.rdbuf();
      const std::string text = s.str();
      std::smatch m;
      if (std::regex_search(text, m, listening)) port_ = std::stoi(m[1]);
      std::this_thread::sleep_for(10ms);
    }
  }
  ~ServeSim() {
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  std::string url() const { return "ws://127.0.0.1:" + std::to_string(port_); }
  bool ok() const { return port_ != 0; }

 private:
  std::string scenario_, log_;
  pid_t pid_ = -1;
  int port_ = 0;
};

std::string subscribe(const std::string& topic, const std::string& type) {
  cn::Subscribe s;
  s.topic = topic;
  s.type = type;
  return cn::encode(s);
}

std::string publish(const std::string& topic, nlohmann::json msg) {
  cn::Publish p;
  p.topic = topic;
  p.msg = std::move(msg);
  return cn::encode(p);
}

// Waits until the client is connected (greeting sent).
bool connect(cn::WebSocketClient& c) {
  for (int k = 0; k < 500 && !c.connected(); ++k) std::this_thread::sleep_for(2ms);
  std::this_thread::sleep_for(50ms);  // the greeting's subscriptions are in
  c.drain();
  return c.connected();
}

void report(benchmark::State& state, std::vector<double> us) {
  if (us.empty()) return;
  std::sort(us.begin(), us.end());
  const auto at = [&](double q) {
    return us[std::min(us.size() - 1, static_cast<std::size_t>(q * us.size()))];
  };
  state.counters["p50_us"] = at(0.50);
  state.counters["p99_us"] = at(0.99);
}

void BM_CommandToOdometry(benchmark::State& state) {
  ServeSim sim(static_cast<double>(state.range(0)));
  if (!sim.ok()) return state.SkipWithError("serve-sim did not start");
  const std::string odom_type = cn::ros_type(cn::kOdometryType, cn::RosVersion::ros2);
  cn::WebSocketClient c(sim.url(), {}, {}, {subscribe("/R1/odom", odom_type)});
  if (!connect(c)) return state.SkipWithError("no connection");
  std::vector<double> us;
  double v = 0.2;
  for (auto _ : state) {
    v = v == 0.2 ? 0.1 : 0.2;  // each command a change the odometry must show
    const auto t0 = Clock::now();
    c.send(publish("/R1/cmd_vel", cn::encode_twist({v, 0.0})));
    bool seen = false;
    while (!seen && Clock::now() - t0 < 1s) {
      for (const cn::Incoming& in : c.drain()) {
        const cn::Frame f = cn::decode_frame(in.text);
        const auto* p = std::get_if<cn::Publish>(&f);
        if (!p) continue;
        const auto o = cn::decode_odometry(p->msg);
        const auto* m = std::get_if<cn::OdometryMessage>(&o);
        if (m && std::abs(m->twist.v - v) < 0.02) seen = true;
      }
    }
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  report(state, std::move(us));
}

void BM_RoundTrip(benchmark::State& state) {
  ServeSim sim(1.0);
  if (!sim.ok()) return state.SkipWithError("serve-sim did not start");
  const std::string type = cn::ros_type(cn::kStringType, cn::RosVersion::ros2);
  cn::WebSocketClient c(sim.url(), {}, {}, {subscribe("/robocoop/swarm", type)});
  if (!connect(c)) return state.SkipWithError("no connection");
  std::vector<double> us;
  int k = 0;
  for (auto _ : state) {
    const std::string id = std::to_string(++k);
    const auto t0 = Clock::now();
    c.send(publish("/robocoop/swarm", {{"data", id}}));
    bool back = false;
    while (!back && Clock::now() - t0 < 1s)
      for (const cn::Incoming& in : c.drain()) {
        const cn::Frame f = cn::decode_frame(in.text);
        const auto* p = std::get_if<cn::Publish>(&f);
        back = back || (p && p->msg.value("data", "") == id);
      }
    us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - t0).count());
  }
  report(state, std::move(us));
}

void BM_MessagesPerSecond(benchmark::State& state) {
  ServeSim sim(1.0);
  if (!sim.ok()) return state.SkipWithError("serve-sim did not start");
  const std::string type = cn::ros_type(cn::kStringType, cn::RosVersion::ros2);
  cn::LinkLimits limits;
  limits.max_queue = 1 << 16;
  limits.max_inbound = 1 << 16;
  cn::WebSocketClient c(sim.url(), limits, {}, {subscribe("/robocoop/swarm", type)});
  if (!connect(c)) return state.SkipWithError("no connection");
  constexpr int kBurst = 1000;
  std::int64_t received = 0;
  for (auto _ : state) {
    for (int i = 0; i < kBurst; ++i)
      c.send(publish("/robocoop/swarm", {{"data", "swarm message"}}));
    int got = 0;
    const auto t0 = Clock::now();
    while (got < kBurst && Clock::now() - t0 < 5s) {
      for (const cn::Incoming& in : c.drain())
        got += in.kind == cn::Incoming::Kind::message ? 1 : 0;
      if (got < kBurst) std::this_thread::sleep_for(50us);
    }
    received += got;
  }
  state.counters["messages_per_s"] =
      benchmark::Counter(static_cast<double>(received), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_CommandToOdometry)
    ->ArgName("speed")
    ->Arg(1)
    ->Arg(20)
    ->Arg(50)
    ->Iterations(500)
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();
BENCHMARK(BM_RoundTrip)->Iterations(5000)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_MessagesPerSecond)->Iterations(50)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
