#include "robocoop/experiments/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "robocoop/agents/robot.hpp"
#include "robocoop/behaviours/actuation/energy.hpp"
#include "robocoop/behaviours/tracking/formation.hpp"
#include "robocoop/environment/random.hpp"
#include "robocoop/environment/simulator.hpp"
#include "robocoop/interactions/ioda_strategy.hpp"
#include "fleet.hpp"
#include "worker_pool.hpp"

namespace robocoop::experiments {

std::optional<double> RunResult::metric(const std::string& name) const {
  for (const MetricRow& m : metrics)
    if (m.name == name) return m.value;
  return std::nullopt;
}

namespace {

constexpr std::size_t kFlushRows = 1000;

// Root-mean-square accumulator.
struct Rms {
  double sum = 0.0;
  std::uint64_t n = 0;
  void add(double e) {
    sum += e * e;
    ++n;
  }
  double value() const { return std::sqrt(sum / static_cast<double>(n)); }
};

}  // namespace

class Simulation::Run {
 public:
  Run(const Scenario& sc, const RunOptions& options)
      : sc_(sc),
        options_(options),
        sim_(sc.world, bodies_of(sc), sc.radio, sc.seed, sc.timing.physics_dt),
        pool_(options.threads),
        record_steps_(sc.timing.control_steps *
                      std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(
                                                     sc.record_every / sc.timing.control_dt)))),
        last_step_(static_cast<std::uint64_t>(std::llround(sc.duration / sc.timing.physics_dt))) {
    const agents::RobotTiming timing{sc.timing.control_dt, sc.timing.strategy_period,
                                     sc.timing.horizon};
    const auto family_of = families_of(sc);
    for (std::size_t i = 0; i < sc.agents.size(); ++i) {
      const AgentSpec& a = sc.agents[i];
      const FamilySpec& f = sc.families[a.family];
      robots_.push_back(make_robot(sc, i, timing, family_of));
      energy_.emplace_back(f.energy);
      if (a.goal) ++with_goal_;
      if (a.leader || a.follow_nearest) has_followers_ = true;
    }
    reached_at_.assign(sc.agents.size(), -1.0);
    path_length_.assign(sc.agents.size(), 0.0);
  }

  // One pass of the loop: at the current time, the blocks that are due and the records; then
  // the physics step to the next time, unless the run is over.
  bool step() {
    if (finished_) return false;
    if (!started_) {
      note_collisions();
      started_ = true;
    }
    const std::uint64_t k = sim_.step_count();
    if (k % sc_.timing.control_steps == 0) control(k);
    finished_ = k >= last_step_ || done();
    if (k % record_steps_ == 0 || finished_) record();
    if (!finished_) physics();
    return !finished_;
  }

  bool finished() const { return finished_; }
  double time() const { return sim_.time(); }

  RunResult finish() {
    flush(true);
    RunResult result;
    result.sim_time_s = sim_.time();
    result.wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    result.metrics = metrics(result.sim_time_s, result.wall_s);
    result.poses = std::move(kept_poses_);
    result.event_count = event_count_;
    result.decision_count = decision_count_;

    return result;
  }

 private:
  bool done() const {
    return sc_.stop_when == StopWhen::all_goals_reached && with_goal_ > 0 && reached_ == with_goal_;
  }

  void control(std::uint64_t k) {
    pool_.run(robots_.size(), [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        sim_.sense(i, k % sc_.families[sc_.agents[i].family].scan_steps == 0);
        robots_[i].control(sim_.io(i));
      }
    });
    for (agents::Robot& r : robots_) {
      if (r.has_decisions()) {
        decision_count_ += r.decisions().size();
        for (const agents::DecisionRecord& d : r.decisions()) {
          if (!options_.sink) break;
          std::string targets;
          for (std::uint32_t t : d.targets) {
            if (!targets.empty()) targets += ',';
            targets += sc_.agents[t].id;
          }
          decisions_.push_back({d.t, r.index(), std::string(d.interaction), std::move(targets),
                                d.priority, std::string(d.policy)});
        }
        r.clear_decisions();
      }
      if (!r.has_events()) continue;
      for (agents::AgentEvent& e : r.take_events()) {
        if (e.kind == "comm_break") ++comm_breaks_;
        if (e.kind == "cooperation_start") ++cooperations_;
        if (e.kind == "deadlock_detected") ++deadlocks_;

        std::string detail = e.other >= 0 ? sc_.agents[static_cast<std::size_t>(e.other)].id : "";
        if (!e.detail.empty()) detail += (detail.empty() ? "" : ": ") + e.detail;
        event(r.index(), e.kind, std::move(detail));
      }
    }
    if (sim_.time() + 1e-9 < sc_.transient) return;
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      if (sim_.stopped(i)) continue;
      const agents::RobotTelemetry& tm = robots_[i].telemetry();
      const behaviours::Pose2& p = sim_.pose(i);
      if (tm.has_reference && !tm.holding)
        tracking_.add(std::hypot(p.x - tm.reference.pose.x, p.y - tm.reference.pose.y));
      // A robot's own estimate against the truth, where it has one (not for ground truth).
      if (robots_[i].config().localisation != agents::LocalisationMethod::ground_truth &&
          tm.has_estimate)
        localisation_.add(std::hypot(p.x - tm.estimate.x, p.y - tm.estimate.y));
      // A follower's slot is relative to the leader it follows now (its configured one, or the
      // one the local-leader rule chose).
      const auto& leader = robots_[i].strategy().leader;
      if (robots_[i].task().follower() && leader) {
        const Eigen::Vector2d slot =
            behaviours::slot_position(sim_.pose(*leader), sc_.agents[i].offset);
        formation_.add(std::hypot(p.x - slot.x(), p.y - slot.y()));
      }
    }
  }

  void physics() {
    sim_.step();
    const double dt = sc_.timing.physics_dt;
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      const behaviours::Twist& u = sim_.twist(i);
      path_length_[i] += std::abs(u.v) * dt;
      energy_[i].add(u, dt);
    }
    note_collisions();
    const double t = sim_.time();
    for (std::size_t i = 0; i < sc_.agents.size(); ++i) {
      if (reached_at_[i] >= 0.0) continue;
      if (at_goal(sc_, i, sim_.pose(i))) {
        reached_at_[i] = t;
        ++reached_;
        event(static_cast<std::uint32_t>(i), "goal_reached", "");
      }
    }
  }

  void note_collisions() {
    for (const environment::Collision& c : sim_.collisions()) {
      if (c.other_robot >= 0) {
        ++collisions_robot_;
        event(c.robot, "collision",
              "robot " + sc_.agents[static_cast<std::size_t>(c.other_robot)].id);
      } else {
        ++collisions_obstacle_;
        event(c.robot, "collision",
              c.obstacle == environment::ObstacleMap::kWalls
                  ? "bounds"
                  : "obstacle " + sc_.world.obstacles[static_cast<std::size_t>(c.obstacle)].id);
      }
    }
  }

  void record() {
    const double t = sim_.time();
    // The per-step checks are exact near contact; only while nothing came that close are the
    // far minima sampled, exactly, at the record times.
    const bool far_apart =
        robots_.size() > 1 && sim_.near_min_separation() >= sim_.separation_exact_below();
    const bool far_from_obstacles =
        sim_.near_min_clearance() >= environment::Simulator::near_margin;
    for (std::size_t i = 0; i < robots_.size() && (far_apart || far_from_obstacles); ++i) {
      if (far_apart)
        sampled_separation_ = std::min(sampled_separation_, sim_.nearest_robot_distance(i));
      if (far_from_obstacles) sampled_clearance_ = std::min(sampled_clearance_, sim_.clearance(i));
    }
    if (!options_.sink && !options_.keep_poses) return;
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      const behaviours::Pose2& p = sim_.pose(i);
      const behaviours::Twist& u = sim_.twist(i);
      PoseRow row = pose_row(t, static_cast<std::uint32_t>(i), p, u, robots_[i].telemetry());
      if (options_.keep_poses) kept_poses_.push_back(row);
      if (options_.sink) poses_.push_back(std::move(row));
    }
    flush(false);
  }

  void event(std::uint32_t agent, std::string kind, std::string detail) {
    ++event_count_;
    if (options_.sink) events_.push_back({sim_.time(), agent, std::move(kind), std::move(detail)});
  }

  void flush(bool all) {
    if (!options_.sink) return;
    if (all || poses_.size() >= kFlushRows) {
      options_.sink->poses(poses_);
      poses_.clear();
    }
    if (all || events_.size() >= kFlushRows) {
      options_.sink->events(events_);
      events_.clear();
    }
    if (all || decisions_.size() >= kFlushRows) {
      options_.sink->decisions(decisions_);
      decisions_.clear();
    }
  }

  std::vector<MetricRow> metrics(double sim_time, double wall) const {
    std::vector<MetricRow> m;
    const auto add = [&](const char* name, double v) { m.push_back({name, v}); };
    if (with_goal_ > 0) {
      if (reached_ == with_goal_)
        add("makespan_s", *std::max_element(reached_at_.begin(), reached_at_.end()));
      add("makespan_lower_bound_s", makespan_lower_bound(sc_));
      add("goals_reached", static_cast<double>(reached_));
    }
    add("robots", static_cast<double>(robots_.size()));
    add("collisions_robot", static_cast<double>(collisions_robot_));
    add("collisions_obstacle", static_cast<double>(collisions_obstacle_));
    if (robots_.size() > 1)
      add("min_separation_m", std::min(sim_.near_min_separation(), sampled_separation_));
    add("min_clearance_m", std::min(sim_.near_min_clearance(), sampled_clearance_));
    if (robots_.size() > 1) add("comm_breaks", static_cast<double>(comm_breaks_));
    double length = 0.0, energy = 0.0;
    for (std::size_t i = 0; i < robots_.size(); ++i) {
      length += path_length_[i];
      energy += energy_[i].joules();
    }
    add("path_length_m", length);
    add("energy_j", energy);
    if (tracking_.n > 0) add("tracking_rmse_m", tracking_.value());
    if (has_followers_ && formation_.n > 0) add("formation_rmse_m", formation_.value());
    if (localisation_.n > 0) add("localisation_rmse_m", localisation_.value());
    // The flatness planner's solves, over every robot that plans.
    std::uint64_t solves = 0, failures = 0;
    std::vector<double> ms;
    bool plans = false;
    for (const agents::Robot& r : robots_) {
      const agents::PlannerStats& s = r.planner_stats();
      plans =
          plans || (r.config().planner == agents::PlannerMethod::flatness && !r.task().follower());
      solves += s.solves;
      failures += s.failures;
      ms.insert(ms.end(), s.solve_ms.begin(), s.solve_ms.end());
    }
    if (plans) {
      add("planner_solves", static_cast<double>(solves));
      add("planner_failures", static_cast<double>(failures));
      if (!ms.empty()) {
        add("planner_ms_p50", percentile(ms, 0.50));
        add("planner_ms_p99", percentile(ms, 0.99));
      }
    }
    if (sc_.strategy) add("cooperations", static_cast<double>(cooperations_));
    if (sc_.strategy && with_goal_ > 0) add("deadlocks", static_cast<double>(deadlocks_));
    // The Safety block's changes to the trackers' commands, over every robot that runs one.
    std::uint64_t interventions = 0;
    bool filtered = false;
    for (const agents::Robot& r : robots_) {
      filtered = filtered || r.safety_enabled();
      interventions += r.safety_interventions();
    }
    if (filtered) add("safety_interventions", static_cast<double>(interventions));
    add("sim_time_s", sim_time);
    add("wall_s", wall);
    add("realtime_factor", wall > 0.0 ? sim_time / wall : std::numeric_limits<double>::max());
    return m;
  }

  const Scenario& sc_;
  RunOptions options_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  bool started_ = false;
  bool finished_ = false;
  environment::Simulator sim_;
  WorkerPool pool_;
  std::uint64_t record_steps_;
  std::uint64_t last_step_;
  std::vector<agents::Robot> robots_;
  std::vector<behaviours::EnergyMeter> energy_;
  std::vector<double> reached_at_;
  std::vector<double> path_length_;
  std::size_t with_goal_ = 0;
  std::size_t reached_ = 0;
  bool has_followers_ = false;
  std::uint64_t collisions_robot_ = 0;
  std::uint64_t collisions_obstacle_ = 0;
  std::uint64_t comm_breaks_ = 0;
  double sampled_separation_ = std::numeric_limits<double>::infinity();
  double sampled_clearance_ = std::numeric_limits<double>::infinity();
  Rms tracking_;
  Rms formation_;
  Rms localisation_;
  std::vector<PoseRow> poses_;
  std::vector<PoseRow> kept_poses_;
  std::vector<EventRow> events_;
  std::vector<DecisionRow> decisions_;
  std::size_t decision_count_ = 0;
  std::uint64_t cooperations_ = 0;
  std::uint64_t deadlocks_ = 0;

  std::size_t event_count_ = 0;
};

Simulation::Simulation(const Scenario& scenario, const RunOptions& options)
    : run_(std::make_unique<Run>(scenario, options)) {}
Simulation::~Simulation() = default;
bool Simulation::step() {
  return run_->step();
}
bool Simulation::finished() const {
  return run_->finished();
}
double Simulation::time() const {
  return run_->time();
}
RunResult Simulation::finish() {
  return run_->finish();
}

RunResult run_scenario(const Scenario& scenario, const RunOptions& options) {
  Simulation sim(scenario, options);
  while (sim.step()) {
  }
  return sim.finish();
}

}  // namespace robocoop::experiments
