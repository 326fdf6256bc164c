// `robocoop agent`: one robot's blocks, in their own process, driving its body through rosbridge
// (docs/connector.md): a real robot's rosbridge_server, or `robocoop serve-sim`. Decentralised as
// in the seed: the robot knows the scenario (its task, the known map), what its body measures,
// and what its neighbours broadcast on the swarm topic; nothing else.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <thread>

#include "../fleet.hpp"
#include "commands.hpp"
#include "robocoop/environment/connectors/rosbridge_robot.hpp"
#include "robocoop/experiments/background_sink.hpp"
#include "robocoop/experiments/database.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace robocoop::experiments::cli {

namespace cn = environment::connectors;

namespace {

using Clock = std::chrono::steady_clock;

// Its own robot's rows, as `run --db` records every robot's (docs/connector.md): poses as its
// body reports them (the odometry pose: the agent knows no other truth), its estimate and
// reference, its events (the connector's too) and decisions, and its metrics at the end.
class AgentRecord {
 public:
  AgentRecord(const std::string& path, const Scenario& sc, const std::string& scenario_file,
              std::uint32_t index)
      : index_(index) {
    for (const AgentSpec& a : sc.agents) ids_.push_back(a.id);
    const std::filesystem::path parent = std::filesystem::path(path).parent_path();
    if (!parent.empty()) std::filesystem::create_directories(parent);
    db_ = std::make_unique<Database>(path);
    std::ifstream in(scenario_file, std::ios::binary);
    std::stringstream text;
    text << in.rdbuf();
    const std::int64_t experiment = db_->add_experiment(sc.name, "run", text.str());
    run_ = db_->add_run(experiment, scenario_file, sc.seed, sc.params_json);
    const AgentSpec& me = sc.agents[index];
    const AgentRow row{me.id, sc.families[me.family].name, sc.families[me.family].model};
    db_->add_agents(run_, std::span<const AgentRow>(&row, 1));
    sink_.emplace(*db_, run_, ids_);
    background_.emplace(*sink_);
  }

  void pose(double t, const behaviours::Pose2& p, const behaviours::Twist& u,
            const agents::RobotTelemetry& tm) {
    poses_.push_back(pose_row(t, index_, p, u, tm));
    if (poses_.size() >= 256) flush();
  }
  void event(double t, std::string kind, std::string detail) {
    events_.push_back({t, index_, std::move(kind), std::move(detail)});
  }
  void decision(DecisionRow row) { decisions_.push_back(std::move(row)); }

  void finish(std::vector<MetricRow> metrics, double wall_s) {
    flush();
    background_->drain();
    db_->finish_run(run_, metrics, "done", wall_s, "");
  }
  std::int64_t run() const { return run_; }

 private:
  void flush() {
    background_->poses(poses_);
    background_->events(events_);
    background_->decisions(decisions_);
    poses_.clear();
    events_.clear();
    decisions_.clear();
  }

  std::uint32_t index_;
  std::vector<std::string> ids_;
  std::unique_ptr<Database> db_;
  std::int64_t run_ = 0;
  std::optional<DatabaseSink> sink_;
  std::optional<BackgroundSink> background_;
  std::vector<PoseRow> poses_;
  std::vector<EventRow> events_;
  std::vector<DecisionRow> decisions_;
};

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
    if (!args.db.empty() && std::filesystem::is_directory(args.db))
      throw InputError({args.db, 1, 1}, "--db path is a directory");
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
  spec.landmarks = landmark_ids(sc);
  // The known map: the obstacles within the range sensor's reach, as the simulator gives them.
  if (sc.map_known) spec.world = sc.world;
  spec.sensor_range = family.sensors.range.max_range;
  // The radio's range and loss, applied on receipt (the network brings every message).
  spec.radio.range = sc.radio.range;
  spec.radio.loss = sc.radio.loss;
  spec.radio.seed = sc.seed;
  cn::RosbridgeRobot body(args.connect, connector_of(sc, index), spec);
  std::optional<AgentRecord> record;
  try {
    if (!args.db.empty()) record.emplace(args.db, sc, args.scenario, spec.index);
  } catch (const std::exception& e) {
    std::cerr << args.db << ":1:1: error: " << e.what() << "\n";
    return 2;
  }
  const double record_every = std::max(sc.record_every, sc.timing.control_dt);
  double next_record = 0.0;
  std::cout << "agent " << me.id << ": connecting to " << args.connect << std::endl;

  // The robot's clock is its body's (odometry stamps: simulated time, or ROS time since the
  // epoch), as the connector's run clock carries it on across a jump of the body's clock
  // (RosbridgeRobot::clock(): never backwards, counting the body's elapsed time). The blocks run
  // once per control period of it, never twice on one stamp, and the scenario's duration counts
  // from the first stamp. Without any measurement for the duration (wall clock), it gives up.
  const Clock::time_point started = Clock::now();
  Clock::time_point last_seen = started;
  const double dt = sc.timing.control_dt;
  double next_control = -std::numeric_limits<double>::infinity(), last_stamp = -1.0;
  std::optional<double> first_stamp;
  double controlled_at = -std::numeric_limits<double>::infinity();
  // The connector's counters at the last control: whether the body's own rate is what spaced
  // two controls (one odometry in between, no stop or new clock), for the warning below.
  std::uint64_t odometry_at_control = 0, breaks_at_control = 0;
  bool warned_slow = false;
  int status = 1;
  for (;;) {
    body.poll();
    for (const cn::ConnectorEvent& e : body.take_events()) {
      std::cout << "agent " << me.id << ": t=" << cn::clock_text(e.t) << " s: " << e.kind
                << (e.detail.empty() ? "" : ": " + e.detail) << std::endl;
      if (record) record->event(std::max(e.t, 0.0), e.kind, e.detail);
    }
    if (body.has_odometry() && body.clock() != last_stamp) {
      if (!first_stamp) first_stamp = body.clock();
      last_stamp = body.clock();
      last_seen = Clock::now();
    }
    const double stamp = body.clock();
    if (body.has_odometry() && !body.stale() && stamp > controlled_at &&
        stamp >= next_control - 1e-6 * dt) {
      // The blocks integrate over control_dt: odometry slower than that slows them down. Not a
      // gap where the body stopped, or a batch this loop took late: those are not its rate.
      const cn::RosbridgeRobotStats counts = body.stats();
      const std::uint64_t breaks = counts.timeouts + counts.clock_resets;
      if (!warned_slow && std::isfinite(controlled_at) && stamp - controlled_at > 1.5 * dt &&
          counts.odometry == odometry_at_control + 1 && breaks == breaks_at_control) {
        std::cerr << "agent " << me.id << ": warning: odometry every " << stamp - controlled_at
                  << " s, slower than control_dt " << dt
                  << " s: the robot's blocks run at the odometry's rate (docs/connector.md)\n";
        warned_slow = true;
      }
      odometry_at_control = counts.odometry;
      breaks_at_control = breaks;
      robot.control(body);
      controlled_at = stamp;
      next_control = std::max(next_control + dt, stamp + dt - 1e-6 * dt);
      const behaviours::Pose2& at = body.odometry_pose();
      const double now = body.clock();
      for (agents::AgentEvent& e : robot.take_events()) {
        std::string detail = e.other >= 0 ? sc.agents[static_cast<std::size_t>(e.other)].id : "";
        if (!e.detail.empty()) detail += (detail.empty() ? "" : ": ") + e.detail;
        if (record) record->event(e.t, e.kind, std::move(detail));
      }
      if (record) {
        for (const agents::DecisionRecord& d : robot.decisions()) {
          std::string targets;
          for (std::uint32_t t : d.targets)
            targets += (targets.empty() ? "" : ",") + sc.agents[t].id;
          record->decision({d.t, spec.index, std::string(d.interaction), std::move(targets),
                            d.priority, std::string(d.policy)});
        }
      }
      robot.clear_decisions();
      const bool done_here = !me.leader && at_goal(sc, index, at);
      // Every record period, and the pose it arrives at.
      if (record && (now >= next_record || done_here)) {
        record->pose(now, at, body.odometry_twist(), robot.telemetry());
        next_record = now + record_every - 1e-9;
      }
      if (done_here) {
        std::cout << "agent " << me.id << ": t=" << cn::clock_text(body.clock()) << " s: goal reached"
                  << std::endl;
        status = 0;
        break;
      }
      // A follower's run ends with its leader's arrival: the robot it follows now (its
      // configured one, or the one `leader: nearest` chose), as the leader last broadcast.
      const std::optional<std::uint32_t> leader =
          robot.task().follower() ? robot.strategy().leader : std::nullopt;
      if (leader) {
        const behaviours::NeighbourState* l = robot.neighbours().find(*leader);
        if (l && at_goal(sc, *leader, l->pose)) {
          std::cout << "agent " << me.id << ": t=" << cn::clock_text(body.clock()) << " s: leader "
                    << sc.agents[*leader].id << " reached its goal" << std::endl;
          status = 0;
          break;
        }
      }
    }
    if ((first_stamp && last_stamp - *first_stamp >= sc.duration) ||
        std::chrono::duration<double>(Clock::now() - last_seen).count() > sc.duration) {
      std::cout << "agent " << me.id << ": the scenario's duration ran out" << std::endl;
      break;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  // Leave the body at rest: the zero command written out before the link closes.
  const std::uint64_t sent = body.stats().link.frames_out;
  body.write({});
  for (int k = 0; k < 200 && body.connected() && body.stats().link.frames_out == sent; ++k) {
    body.poll();
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (record) {
    const double wall = std::chrono::duration<double>(Clock::now() - started).count();
    std::vector<MetricRow> metrics{
        {"robots", 1.0}, {"sim_time_s", std::max(last_stamp, 0.0)}, {"wall_s", wall}};
    if (me.goal) {
      metrics.push_back({"goals_reached", status == 0 ? 1.0 : 0.0});
      if (status == 0) metrics.push_back({"makespan_s", last_stamp});
    }
    const agents::PlannerStats& ps = robot.planner_stats();
    if (ps.solves > 0) {
      metrics.push_back({"planner_solves", static_cast<double>(ps.solves)});
      metrics.push_back({"planner_failures", static_cast<double>(ps.failures)});
      metrics.push_back({"planner_ms_p50", percentile(ps.solve_ms, 0.50)});
      metrics.push_back({"planner_ms_p99", percentile(ps.solve_ms, 0.99)});
    }
    try {
      if (status == 0) record->event(last_stamp, "goal_reached", "");
      record->finish(std::move(metrics), wall);
      std::cout << "agent " << me.id << ": results: " << args.db << " (run " << record->run() << ")"
                << std::endl;
    } catch (const std::exception& e) {
      std::cerr << "robocoop: error: cannot record into " << args.db << ": " << e.what() << "\n";
      return 1;
    }
  }
  return status;
}

}  // namespace robocoop::experiments::cli
