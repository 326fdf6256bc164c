#include "fleet.hpp"

#include <algorithm>
#include <cmath>

#include "robocoop/environment/random.hpp"
#include "robocoop/interactions/ioda_strategy.hpp"

namespace robocoop::experiments {

std::vector<environment::BodySpec> bodies_of(const Scenario& sc) {
  std::vector<environment::BodySpec> bodies;
  bodies.reserve(sc.agents.size());
  for (const AgentSpec& a : sc.agents) {
    const FamilySpec& f = sc.families[a.family];
    environment::BodySpec& b = bodies.emplace_back();
    b.id = a.id;
    b.radius = f.robot.radius;
    b.sensors = f.sensors;
    b.start = a.pose;
    // A car steers (within its steering limit) instead of driving two wheels apart.
    if (f.robot.car_like) {
      b.car_like = f.robot.car_like;
    } else {
      b.wheels = environment::WheelDrive{f.robot.wheels, f.robot.wheel_loop};
    }
  }
  for (const DisturbanceSpec& d : sc.disturbances)
    if (!d.planner_fault && d.agent) bodies[*d.agent].disturbances.push_back(d.disturbance);
  return bodies;
}

std::shared_ptr<const std::vector<std::uint32_t>> families_of(const Scenario& sc) {
  auto family_of = std::make_shared<std::vector<std::uint32_t>>();
  for (const AgentSpec& a : sc.agents) family_of->push_back(static_cast<std::uint32_t>(a.family));
  return family_of;
}

agents::Robot make_robot(const Scenario& sc, std::size_t i, const agents::RobotTiming& timing,
                         const std::shared_ptr<const std::vector<std::uint32_t>>& family_of) {
  const AgentSpec& a = sc.agents[i];
  const FamilySpec& f = sc.families[a.family];
  agents::RobotTask task;
  // The baselines that start from the true start are given it; no other method is.
  if (f.robot.localisation == agents::LocalisationMethod::odometry ||
      f.robot.localisation == agents::LocalisationMethod::ekf_bearing)
    task.start = a.pose;
  task.goal = a.goal;
  task.goal_heading = a.goal_heading;
  if (a.leader) task.leader = static_cast<std::uint32_t>(*a.leader);
  task.follow_nearest = a.follow_nearest;
  task.offset = a.offset;
  for (const DisturbanceSpec& d : sc.disturbances)
    if (d.planner_fault && (!d.agent || *d.agent == i)) task.planner_faults.push_back(*d.planner_fault);
  task.fault_seed = environment::Rng::stream(sc.seed, i, environment::Purpose::faults).next();
  std::unique_ptr<agents::StrategyBlock> strategy;
  if (sc.strategy) {
    auto rng = std::make_shared<environment::Rng>(
        environment::Rng::stream(sc.seed, i, environment::Purpose::strategy));
    strategy = std::make_unique<interactions::IodaStrategy>(sc.strategy, family_of, f.strategy,
                                                            [rng] { return rng->next(); });
  }
  return agents::Robot(static_cast<std::uint32_t>(i), f.robot, task, timing, std::move(strategy));
}

PoseRow pose_row(double t, std::uint32_t agent, const behaviours::Pose2& p,
                 const behaviours::Twist& u, const agents::RobotTelemetry& tm) {
  PoseRow row{t, agent, p.x, p.y, p.theta, u.v, u.w, {}, {}, {}, {}, {}};
  if (tm.has_estimate) {
    row.x_est = tm.estimate.x;
    row.y_est = tm.estimate.y;
    row.theta_est = tm.estimate.theta;
  }
  if (tm.has_reference) {
    row.x_ref = tm.reference.pose.x;
    row.y_ref = tm.reference.pose.y;
  }
  return row;
}

bool at_goal(const Scenario& sc, std::size_t agent, const behaviours::Pose2& p) {
  const AgentSpec& a = sc.agents[agent];
  return a.goal && std::hypot(p.x - a.goal->x(), p.y - a.goal->y()) <=
                       sc.families[a.family].robot.goal_tolerance;
}

double makespan_lower_bound(const Scenario& sc) {
  double lb = 0.0;
  for (const AgentSpec& a : sc.agents)
    if (a.goal)
      lb = std::max(lb, std::hypot(a.goal->x() - a.pose.x, a.goal->y() - a.pose.y) /
                            sc.families[a.family].robot.limits.v_max);
  return lb;
}

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const std::size_t rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace robocoop::experiments
