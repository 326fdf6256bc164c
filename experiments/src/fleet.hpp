#pragma once
// A scenario's robots as the runner, serve-sim and the agent build and record them (private to
// experiments/): their simulated bodies, each robot's blocks with its task and strategy, and
// its pose rows.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "robocoop/agents/robot.hpp"
#include "robocoop/environment/simulator.hpp"
#include "robocoop/experiments/records.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace robocoop::experiments {

// Every robot's simulated body, in agent order.
std::vector<environment::BodySpec> bodies_of(const Scenario& sc);

// The family index of every agent, shared by the robots' Strategy blocks.
std::shared_ptr<const std::vector<std::uint32_t>> families_of(const Scenario& sc);

// Robot `i`'s blocks: its task from the scenario, its Strategy block running the scenario's
// IODA program on its own engine with its own random stream.
agents::Robot make_robot(const Scenario& sc, std::size_t i, const agents::RobotTiming& timing,
                         const std::shared_ptr<const std::vector<std::uint32_t>>& family_of);

// A robot's pose row: where it was (p, u: the truth in a simulation, its body's report through
// a connector), with its estimate and reference where it has them.
PoseRow pose_row(double t, std::uint32_t agent, const behaviours::Pose2& p,
                 const behaviours::Twist& u, const agents::RobotTelemetry& tm);

// Whether robot `agent`, at p, is at its goal (within its family's goal_tolerance); false for
// a robot with no goal.
bool at_goal(const Scenario& sc, std::size_t agent, const behaviours::Pose2& p);

// The straight-line lower bound on the makespan: max over the robots with a goal of the
// distance from start to goal over the robot's v_max (0 without goals).
double makespan_lower_bound(const Scenario& sc);

// The q-quantile of the values (nearest rank); `v` not empty.
double percentile(std::vector<double> v, double q);

}  // namespace robocoop::experiments
