#pragma once
// The configuration of a Robot agent's blocks, as resolved from a scenario's family section.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "robocoop/behaviours/actuation/battery.hpp"
#include "robocoop/behaviours/actuation/differential_drive.hpp"
#include "robocoop/behaviours/actuation/energy.hpp"
#include "robocoop/behaviours/actuation/wheel_loop.hpp"
#include "robocoop/behaviours/limits.hpp"
#include "robocoop/behaviours/localisation/ekf_bearing.hpp"
#include "robocoop/behaviours/localisation/landmark_seek.hpp"
#include "robocoop/behaviours/localisation/mono_landmark.hpp"
#include "robocoop/behaviours/models/car_like.hpp"
#include "robocoop/behaviours/perception/scan_obstacles.hpp"
#include "robocoop/behaviours/planning/flatness_planner.hpp"
#include "robocoop/behaviours/planning/guide.hpp"
#include "robocoop/behaviours/planning/reactive_planner.hpp"
#include "robocoop/behaviours/safety/barrier_filter.hpp"
#include "robocoop/behaviours/tracking/kanayama.hpp"
#include "robocoop/behaviours/tracking/sliding_mode.hpp"

namespace robocoop::agents {

enum class PlannerMethod { reactive, flatness };
enum class TrackerMethod { kanayama, sliding_mode };
enum class LocalisationMethod { ground_truth, odometry, mono_landmark, ekf_bearing };
enum class SafetyMethod { none, barrier };

// The Safety block (docs/safety.md): the barrier filter under the tracker's command, or none
// (to measure against).
struct SafetyConfig {
  SafetyMethod method = SafetyMethod::barrier;
  behaviours::BarrierParams barrier;
  // A neighbour gone silent (forgotten by the Communication block) stays a growing disc for
  // this long, then is dropped: by then it is taken to be out of radio range (docs/safety.md).
  double memory = 2.0;  // s
};

// Localisation from one landmark (`mono-landmark`, `ekf-bearing`): which one, where the robot's
// map puts it, and each method's settings (docs/localisation.md).
struct LandmarkLocalisation {
  std::uint32_t landmark = 0;  // index into the world's landmarks (the bearings' `landmark`)
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  behaviours::MonoLandmarkParams mono;
  behaviours::EkfBearingParams ekf;
  // The robot's blocks act once the estimate's position std is at most this (m); until then
  // it seeks fixes (LandmarkSeek).
  double settle_std = 0.05;
  behaviours::LandmarkSeekParams seek;
};

// Where the robot's obstacles come from (the world's `map:`): a known map gives it the file's
// obstacles around it; without one it estimates them from its range scan alone
// (docs/perception.md).
struct PerceptionConfig {
  bool map_known = true;
  behaviours::ScanPerceptionParams scan;
};

struct RobotConfig {
  double radius = 0.2;  // m
  // The radius of the disc the flatness planner keeps clear of obstacles and other robots: a
  // formation leader plans for its whole formation (`planner: { envelope: ... }`; 0: radius).
  double envelope = 0.0;  // m
  double planning_radius() const { return envelope > radius ? envelope : radius; }
  behaviours::MotionLimits limits;
  // A car-like robot (`model: car-like`): its wheelbase and steering limit, which bound its
  // curvature; it has no differential-drive wheels (`wheels` is then unused). None: a unicycle.
  std::optional<behaviours::CarLikeGeometry> car_like;
  behaviours::WheelGeometry wheels;
  behaviours::WheelLoopParams wheel_loop;  // the body's wheel-speed loop (simulated bodies)
  LocalisationMethod localisation = LocalisationMethod::ground_truth;
  LandmarkLocalisation landmark;  // for mono-landmark and ekf-bearing
  PerceptionConfig perception;
  PlannerMethod planner = PlannerMethod::reactive;
  behaviours::ReactiveParams reactive;
  behaviours::FlatnessPlannerParams flatness;
  behaviours::PlannerCost cost = behaviours::PlannerCost::time;  // before the strategy changes it
  bool keep_connected = false;  // flatness: communication constraints on conflicting neighbours
  double comm_range = 10.0;     // m, the radio's, for those constraints
  // The walls, when the robot knows them (the planner keeps inside): lower-left, upper-right.
  std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> bounds;
  // The way from `from` to `to` round `obstacles` as this robot's planner aims along it (its
  // clearance, its walls): the guide's problem, for the navigator and the strategy alike.
  behaviours::GuideProblem guide(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                                 std::span<const behaviours::Obstacle> obstacles) const {
    behaviours::GuideProblem g;
    g.start = from;
    g.goal = to;
    g.obstacles = obstacles;
    g.clearance = planning_radius() + flatness.safety_margin;
    g.bounds = bounds;
    return g;
  }
  TrackerMethod tracker = TrackerMethod::sliding_mode;
  SafetyConfig safety;
  behaviours::KanayamaGains kanayama;  // the kanayama tracker, and the sliding mode's nominal law
  behaviours::SlidingModeGains sliding_mode;  // its switching part
  behaviours::EnergyModel energy;             // for the robot's own account of the energy it uses
  behaviours::BatteryModel battery;
  // With the energy cost (SaveEnergy), the reactive planner cruises at these fractions of the
  // speed and acceleration limits (docs/strategy.md).
  double energy_speed = 0.6;
  double energy_acceleration = 0.5;
  double goal_tolerance = 0.1;     // m
  double broadcast_period = 0.1;   // s, Communication: state broadcasts
  double neighbour_timeout = 0.5;  // s, a neighbour unheard for longer is forgotten
};

// Planner failures injected to test a stack (`disturbances: { kind: planner_failure }`,
// docs/safety.md): within [from, to) each solve of the flatness planner fails with probability
// `share`, as a solver failure would, drawn from the robot's own random stream.
struct PlannerFault {
  double from = 0.0;
  double to = 0.0;
  double share = 0.0;
};

// What this robot is asked to do.
struct RobotTask {
  std::optional<behaviours::Pose2> start;  // the true start, for `localisation: odometry` only
  std::optional<Eigen::Vector2d> goal;
  std::optional<double>
      goal_heading;  // rad: arrive facing it (the flatness planner's final approach)
  std::optional<std::uint32_t> leader;  // agent index of the leader, for a follower
  bool follow_nearest = false;          // a follower of the closest robot (the local-leader rule)
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // slot in the leader's frame
  bool follower() const { return leader || follow_nearest; }
  std::vector<PlannerFault> planner_faults;  // what it is subjected to, for testing
  std::uint64_t fault_seed = 0;              // the seed of its fault stream
};

// The block rates (DESIGN.md §3); physics_dt belongs to the simulator.
struct RobotTiming {
  double control_dt = 0.02;
  double strategy_period = 0.5;  // T_c, also the planner's update period
  double horizon = 2.0;          // T_p
};

}  // namespace robocoop::agents
