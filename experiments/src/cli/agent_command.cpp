// `robocoop agent`: one robot's blocks, in their own process, driving its body through rosbridge
// (docs/connector.md): a real robot's rosbridge_server, or `robocoop serve-sim`. Decentralised as
// in the seed: the robot knows the scenario (its task, the known map), what its body measures,
// and what its neighbours broadcast on the swarm topic; nothing else.
#include <chrono>
#include <cmath>
#include <iostream>
#include <thread>

#include "../fleet.hpp"
#include "commands.hpp"
#include "robocoop/environment/connectors/rosbridge_robot.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace robocoop::experiments::cli {

namespace cn = environment::connectors;

namespace {

using Clock = std::chrono::steady_clock;

}  // namespace

int agent_command(const AgentArgs& args) {
  Scenario sc;
  std::size_t index = 0;
  try {
    sc = load_command_scenario(args.scenario, args.sets, args.seed);
    bool found = false;
    for (std::size_t i = 0; i < sc.agents.size() && !found; ++i)
      if (sc.agents[i].id == args.id) {
        index = i;
        found = true;
      }
    if (!found) throw InputError({"--id", 1, 1}, "no robot '" + args.id + "' in " + args.scenario);
    if (!cn::parse_ws_url(args.connect))
      throw InputError(
          {"--connect", 1, 1},
          "'" + args.connect + "' is not a ws://HOST:PORT URL (e.g. ws://127.0.0.1:9090)");
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }

  const AgentSpec& me = sc.agents[index];
  const FamilySpec& family = sc.families[me.family];
  const agents::RobotTiming timing{sc.timing.control_dt, sc.timing.strategy_period,
                                   sc.timing.horizon};
  agents::Robot robot = make_robot(sc, index, timing, families_of(sc));

  cn::RosbridgeRobotSpec spec;
  spec.index = static_cast<std::uint32_t>(index);
  spec.id = me.id;
  for (const environment::Landmark& l : sc.world.landmarks) spec.landmarks.push_back(l.id);
  // The known map: the obstacles within the range sensor's reach, as the simulator gives them.
  if (sc.map_known) spec.world = sc.world;
  spec.sensor_range = family.sensors.range.max_range;
  // The radio's range and loss, applied on receipt (the network brings every message).
  spec.radio.range = sc.radio.range;
  spec.radio.loss = sc.radio.loss;
  spec.radio.seed = sc.seed;
  cn::RosbridgeRobot body(args.connect, connector_of(sc, index), spec);
  std::cout << "agent " << me.id << ": connecting to " << args.connect << std::endl;

  // The leader whose arrival ends a follower's run.
  const std::optional<std::size_t> leader = me.leader;
  const auto arrived = [&](const behaviours::Pose2& p, const AgentSpec& a) {
    return a.goal && std::hypot(p.x - a.goal->x(), p.y - a.goal->y()) <=
                         sc.families[a.family].robot.goal_tolerance;
  };
  // The robot's clock is its body's (odometry stamps); the blocks run once per control period
  // of it. Without any measurement for the scenario's duration (wall clock), it gives up.
  const Clock::time_point started = Clock::now();
  Clock::time_point last_seen = started;
  double next_control = -1.0, last_stamp = -1.0;
  int status = 1;
  for (;;) {
    body.poll();
    for (const cn::ConnectorEvent& e : body.take_events())
      std::cout << "agent " << me.id << ": t=" << e.t << " s: " << e.kind
                << (e.detail.empty() ? "" : ": " + e.detail) << std::endl;
    if (body.has_odometry() && body.last_stamp() != last_stamp) {
      last_stamp = body.last_stamp();
      last_seen = Clock::now();
    }
    if (body.has_odometry() && !body.stale() && body.last_stamp() >= next_control) {
      robot.control(body);
      next_control = std::max(next_control + sc.timing.control_dt, body.last_stamp());
      const behaviours::Pose2& at = body.odometry_pose();
      if (!me.leader && arrived(at, me)) {
        std::cout << "agent " << me.id << ": t=" << body.last_stamp() << " s: goal reached"
                  << std::endl;
        status = 0;
        break;
      }
      if (leader) {
        const behaviours::NeighbourState* l =
            robot.neighbours().find(static_cast<std::uint32_t>(*leader));
        if (l && arrived(l->pose, sc.agents[*leader])) {
          std::cout << "agent " << me.id << ": t=" << body.last_stamp() << " s: leader "
                    << sc.agents[*leader].id << " reached its goal" << std::endl;
          status = 0;
          break;
        }
      }
    }
    if (last_stamp >= sc.duration ||
        std::chrono::duration<double>(Clock::now() - last_seen).count() > sc.duration) {
      std::cout << "agent " << me.id << ": the scenario's duration ran out" << std::endl;
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  // Leave the body at rest.
  body.write({});
  body.poll();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  return status;
}

}  // namespace robocoop::experiments::cli
