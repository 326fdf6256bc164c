// `robocoop serve-sim`: the scenario's world and robot bodies, simulated in real time (or
// --speed times faster), exposed as a rosbridge v2 server (docs/connector.md). Each robot's body
// publishes what its sensors measure (odometry, scan, compass, bearings) at their rates and
// obeys the velocity commands it receives; its blocks run elsewhere, in an `agent` process or
// any rosbridge client. A body whose commands stop arriving stays still.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <thread>

#include "../fleet.hpp"
#include "commands.hpp"
#include "robocoop/behaviours/limits.hpp"
#include "robocoop/environment/connectors/rosbridge_broker.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace robocoop::experiments::cli {

namespace cn = environment::connectors;

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kLinger = 1.0;  // simulated s after the stop condition first holds
// Wall s between two polls of the broker while waiting for the next step: what a client's
// message may wait before it is routed (docs/PERFORMANCE.md, the connector's round trip).
constexpr double kPollPeriod = 0.0002;
constexpr double kMaxLag = 0.1;  // wall s behind the pace before serve-sim gives up catching up
// Wall s an agent may answer late (beyond the next control step) before its body times its
// command out: its blocks take a few ms, and a loaded machine's scheduler can hold a process for
// a few of its 4 ms ticks. A --speed that leaves less is refused.
constexpr double kMinLateAnswer = 0.02;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One robot's topics and the last command its body received.
struct Exposed {
  cn::ConnectorConfig config;
  cn::RobotTopics topics;
  behaviours::Twist command;
  double command_at = -std::numeric_limits<double>::infinity();  // simulated s
  std::uint64_t bad_commands = 0;
};

std::optional<behaviours::Twist> decode_command(const Exposed& e, const nlohmann::json& msg) {
  if (e.config.twist_stamped) {
    const auto d = cn::decode_twist_stamped(msg);
    if (const auto* m = std::get_if<cn::TwistStampedMessage>(&d)) return m->twist;
    return std::nullopt;
  }
  const auto d = cn::decode_twist(msg);
  if (const auto* t = std::get_if<behaviours::Twist>(&d)) return *t;
  return std::nullopt;
}

}  // namespace

int serve_sim_command(const ServeSimArgs& args) {
  Scenario sc;
  std::string host;
  std::uint16_t port = 0;
  try {
    sc = load_command_scenario(args.scenario, args.sets, args.seed);
    const auto colon = args.listen.rfind(':');
    const std::string port_text = colon == std::string::npos ? "" : args.listen.substr(colon + 1);
    char* end = nullptr;
    const long p = port_text.empty() ? -1 : std::strtol(port_text.c_str(), &end, 10);
    if (colon == std::string::npos || colon == 0 || !end || *end != '\0' || p < 0 || p > 65535)
      throw InputError(
          {"--listen", 1, 1},
          "'" + args.listen + "' is not HOST:PORT (e.g. 127.0.0.1:9090; port 0: any free one)");
    host = args.listen.substr(0, colon);
    port = static_cast<std::uint16_t>(p);
    for (std::size_t i = 0; i < sc.agents.size(); ++i) {
      const double timeout = connector_of(sc, i).timeout;
      // An agent's watchdog counts wall-clock time between odometry messages: they must come
      // well within its timeout, or every robot would stop at every step.
      if (sc.timing.control_dt / args.speed > 0.5 * timeout)
        throw InputError({"--speed", 1, 1},
                         "at --speed " + std::to_string(args.speed) + " odometry comes every " +
                             std::to_string(sc.timing.control_dt / args.speed) +
                             " s of wall clock, too slow for robot " + sc.agents[i].id +
                             "'s watchdog (connector.timeout " + std::to_string(timeout) +
                             " s): raise --speed or the timeout");
      // A body times its commands out in simulated time (below), so that a silent agent's robot
      // drives on for at most `timeout` of the world's time whatever --speed, as a real base
      // controller does in its own. Its agent answers in wall time, though: with one command
      // per control step, a command later than (timeout - control_dt) / speed s of wall clock
      // stops the robot. Robots stay safe either way; this keeps them from stopping at every
      // hiccup of a busy machine (--speed 3 and the default 0.3 s leave 93 ms).
      const double late = (timeout - sc.timing.control_dt) / args.speed;
      if (late < kMinLateAnswer)
        throw InputError({"--speed", 1, 1},
                         "at --speed " + std::to_string(args.speed) + " robot " + sc.agents[i].id +
                             " stops when its agent answers " + std::to_string(late) +
                             " s of wall clock late (connector.timeout " + std::to_string(timeout) +
                             " s of simulated time, less a control period), under the " +
                             std::to_string(kMinLateAnswer) +
                             " s a busy machine needs: lower --speed or raise the timeout");
    }
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }

  environment::Simulator sim(sc.world, bodies_of(sc), sc.radio, sc.seed, sc.timing.physics_dt);
  cn::LinkLimits limits;
  // One server carries every robot's traffic: the most generous of their limits.
  if (!sc.agents.empty()) {
    limits.max_frame_bytes = 0;
    limits.max_queue = 0;
  }
  for (std::size_t i = 0; i < sc.agents.size(); ++i) {
    const cn::ConnectorConfig c = connector_of(sc, i);
    limits.max_frame_bytes = std::max(limits.max_frame_bytes, c.max_frame_bytes);
    limits.max_queue = std::max(limits.max_queue, c.max_queue);
  }
  // Every robot's agent, and as many observers again (roslibjs clients, recorders).
  limits.max_connections = std::max<std::size_t>(limits.max_connections, 2 * sc.agents.size() + 16);
  std::unique_ptr<cn::RosbridgeBroker> broker;
  try {
    broker = std::make_unique<cn::RosbridgeBroker>(host, port, limits);
  } catch (const std::exception& e) {
    std::cerr << "--listen:1:1: error: " << e.what() << "\n";
    return 2;
  }

  std::vector<Exposed> exposed(sc.agents.size());
  try {
    for (std::size_t i = 0; i < sc.agents.size(); ++i) {
      Exposed& e = exposed[i];
      e.config = connector_of(sc, i);
      e.topics = connector_topics(sc, i);
      // What a body measures is the simulation's alone: no client may publish a robot's
      // odometry (or scan, compass, bearings) and mislead its agent.
      const auto own = cn::Publishers::local_only;
      broker->advertise(e.topics.odom, cn::ros_type(cn::kOdometryType, e.config.ros), own);
      broker->advertise(e.topics.scan, cn::ros_type(cn::kLaserScanType, e.config.ros), own);
      broker->advertise(e.topics.compass, cn::ros_type(cn::kFloat64Type, e.config.ros), own);
      for (const std::string& bearing : e.topics.bearings)
        broker->advertise(bearing, cn::ros_type(cn::kFloat64Type, e.config.ros), own);
      broker->listen(e.topics.cmd_vel, cn::command_type(e.config));
    }
  } catch (const std::invalid_argument& e) {
    // `check` refuses topics robots share; this is in case a topic slipped past it.
    std::cerr << args.scenario << ":1:1: error: " << e.what() << "\n";
    return 2;
  }
  std::cout << "serve-sim: " << sc.name << ", " << sc.agents.size() << " robots, listening on ws://"
            << host << ":" << broker->port() << std::endl;

  const double speed = args.speed;
  const double dt = sc.timing.physics_dt;
  const std::uint64_t last_step = static_cast<std::uint64_t>(std::llround(sc.duration / dt));
  std::vector<bool> reached(sc.agents.size(), false);
  std::size_t with_goal = 0, reached_count = 0, collisions = 0;
  for (const AgentSpec& a : sc.agents) with_goal += a.goal ? 1 : 0;
  double min_separation = std::numeric_limits<double>::infinity();
  // Catching up packs simulated time into wall time no agent can answer in, and commands time
  // out in simulated time: a backlog worth more than half a command's life (less two control
  // periods) is dropped rather than raced through, or every robot would stop.
  double max_lag = kMaxLag;
  for (const Exposed& e : exposed)
    max_lag = std::min(max_lag, 0.5 * std::max(e.config.timeout - 2.0 * sc.timing.control_dt, 0.0) / speed);
  Clock::time_point t0 = Clock::now();
  bool stop_condition = false;
  double stopped_at = sc.duration;
  for (;;) {
    const std::uint64_t k = sim.step_count();
    const double t = sim.time();
    // Paced: simulated time t is due at wall time t / speed; meanwhile the broker is served.
    for (;;) {
      broker->poll();
      const double ahead = t / speed - seconds_since(t0);
      // Far behind (a stalled machine): carry on from now rather than race through the backlog
      // with commands the agents gave for another time.
      if (ahead < -max_lag)
        t0 += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(-ahead));
      if (ahead <= 0.0) break;
      std::this_thread::sleep_for(std::chrono::duration<double>(std::min(ahead, kPollPeriod)));
    }
    if (k % sc.timing.control_steps == 0) {
      for (std::size_t i = 0; i < sc.agents.size(); ++i) {
        Exposed& e = exposed[i];
        const FamilySpec& f = sc.families[sc.agents[i].family];
        sim.sense(i, k % f.scan_steps == 0);
        const environment::Measurements& m = sim.io(i).read();
        cn::OdometryMessage odom;
        odom.stamp = t;
        odom.pose = sim.pose(i);  // the body's odometry frame is the world's (docs/connector.md)
        odom.twist = {m.odometry.u, m.odometry.w};
        broker->publish(e.topics.odom, cn::encode_odometry(odom, e.config.ros));
        if (m.compass) broker->publish(e.topics.compass, cn::encode_float64(*m.compass));
        for (const environment::BearingReading& b : m.bearings)
          if (b.landmark < e.topics.bearings.size())
            broker->publish(e.topics.bearings[b.landmark], cn::encode_float64(b.alpha));
        if (m.scan_is_new && broker->subscribers(e.topics.scan) > 0)
          broker->publish(e.topics.scan,
                          cn::encode_laser_scan(m.scan, e.config.ros, e.config.ns + "/base_scan"));
        for (const nlohmann::json& msg : broker->take(e.topics.cmd_vel)) {
          const auto command = decode_command(e, msg);
          if (!command || !std::isfinite(command->v) || !std::isfinite(command->w)) {
            ++e.bad_commands;
            continue;
          }
          // A body cannot go beyond its limits, whatever a client asks (a huge but finite
          // command would throw the simulation far off its world).
          e.command = behaviours::clamp_twist(*command, f.robot.limits);
          e.command_at = t;
        }
        // A silent agent's body stays still: its last command holds only for the watchdog's
        // period, in simulated time (the body's own clock, as a real base controller's).
        const bool fresh = t - e.command_at <= e.config.timeout;
        sim.io(i).write(fresh ? e.command : behaviours::Twist{});
      }
    }
    for (std::size_t i = 0; i < sc.agents.size(); ++i) {
      if (reached[i] || !at_goal(sc, i, sim.pose(i))) continue;
      reached[i] = true;
      ++reached_count;
      std::cout << "serve-sim: t=" << t << " s: " << sc.agents[i].id << " reached its goal"
                << std::endl;
    }
    // Once the stop condition holds the world goes on a little (the robots hold at their
    // goals), so that every agent sees its arrival in its odometry before the link goes.
    if (!stop_condition && sc.stop_when == StopWhen::all_goals_reached && with_goal > 0 &&
        reached_count == with_goal) {
      stop_condition = true;
      stopped_at = t;
    }
    if ((stop_condition && t >= stopped_at + kLinger) || k >= last_step) break;
    sim.step();
    for (const environment::Collision& c : sim.collisions()) {
      ++collisions;
      std::cout << "serve-sim: t=" << sim.time() << " s: collision of " << sim.id(c.robot)
                << std::endl;
    }
    if (sc.agents.size() > 1) min_separation = std::min(min_separation, sim.near_min_separation());
  }
  // What is queued still goes out.
  const Clock::time_point flush = Clock::now();
  while (seconds_since(flush) < 0.1) {
    broker->poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::cout << "serve-sim: stopped at t=" << (stop_condition ? stopped_at : sim.time()) << " s ("
            << (stop_condition ? "all goals reached" : "duration") << "): goals " << reached_count
            << "/" << with_goal << ", collisions " << collisions;
  if (std::isfinite(min_separation)) std::cout << ", min separation " << min_separation << " m";
  std::cout << std::endl;
  return stop_condition || sc.stop_when == StopWhen::duration ? 0 : 1;
}

}  // namespace robocoop::experiments::cli
