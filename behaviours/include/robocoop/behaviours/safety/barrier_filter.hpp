#pragma once
// The safety layer beneath every planner and tracker (`safety: { method: barrier }`, the
// default; docs/safety.md): a decentralised control-barrier-function filter that changes the
// tracker's command as little as it can so that the robot keeps its safe distance from every
// neighbour it heard of, every obstacle it knows or senses, and the walls, whatever the planner
// and the strategy decided.
//
// After Wang, Ames and Egerstedt (IEEE T-RO 2017), on a look-ahead point so that a unicycle's
// input enters at first order: p = c + l (cos th, sin th), p' = v h + l w h_perp, so in the
// robot's frame u = (v, l w) and the command is (u1, u2 / l). For each thing near, with d the
// distance of p from it, g the unit direction from it to p and s = d - D the distance to spare
// (D the safe distance for p: both radii, both look-aheads, the margins),
//   obstacle, wall:        g . p' >= -beta(s)
//   neighbour (reciprocal, each robot takes half):  g . p' >= -beta2(s) / 2
//   beta(s) = min(gamma s, sqrt(2 a s)) for s >= 0, gamma s below,
// with a the braking deceleration assumed (a share of a_max; for a pair, the sum of both): the
// square-root branch is the braking-aware barrier, which keeps every approach slow enough to
// stop before the safe distance within the acceleration limits (Wang et al.; the exponential /
// higher-order CBFs of Nguyen & Sreenath, Xiao & Belta); the linear branch, near the boundary,
// the classic one. Subject to the speed and turn-rate limits and to what one control period's
// accelerations can reach from the last command (so that what the filter asks is what the
// body does), and, for a car-like robot, to its curvature bound (|w| <= kappa |v|: a cone in
// u). The programme (halfplane_qp.hpp) is the projection of the nominal command onto these
// half-planes. While the state is safe a stop is feasible up to the deceleration bound; when
// nothing is feasible within one period's reach the robot brakes as hard as it may
// (`stopped`), never NaN.
#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "robocoop/behaviours/limits.hpp"
#include "robocoop/behaviours/planning/obstacle.hpp"
#include "robocoop/behaviours/pose.hpp"

namespace robocoop::behaviours {

struct BarrierParams {
  double gain = 4.0;        // gamma, 1/s: how fast the distance to spare may shrink
  double margin = 0.02;     // m, added to every safe distance
  double lookahead = 0.05;  // l, m: the controlled point ahead of the centre
  double braking = 0.8;     // share of a_max the braking branch assumes (the rest: tracking, lag)
  double latency = 0.06;    // s: the command acts this late (control period, wheel loop)
};

// A neighbour as heard: where its centre is now (its report brought forward), with how far off
// that may be (age, localisation), and whether it takes its half (it runs the filter and hears
// this robot) or must be avoided alone (a neighbour gone silent).
struct SafetyNeighbour {
  int id = -1;  // for the caller's messages
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double heading = 0.0;
  Eigen::Vector2d velocity = Eigen::Vector2d::Zero();  // its centre's, as it reported
  double turn_rate = 0.0;                              // rad/s, as it reported
  double speed_uncertainty = 0.0;  // m/s: how much faster toward this robot it may be by now
  double radius = 0.2;
  double uncertainty = 0.0;  // m
  bool reciprocal = true;
};

struct SafetyProblem {
  Pose2 pose;                   // the robot's own estimate
  double position_error = 0.0;  // m, of that estimate
  double radius = 0.2;
  MotionLimits limits;
  std::optional<double> max_curvature;  // kappa_max (1/m) of a car-like robot
  Twist nominal;                        // the tracker's command
  Twist previous;                       // the last command (one period's reach from it)
  double control_dt = 0.02;
  std::span<const SafetyNeighbour> neighbours;
  std::span<const Obstacle> obstacles;                                // known or sensed
  std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> bounds;  // walls: min, max
};

struct SafetyResult {
  Twist command;
  bool changed = false;  // the command differs from the nominal within one period's reach
  bool stopped = false;  // nothing within reach was safe: the robot brakes as hard as it may
  // What binds most (the row with the least to spare): "neighbour", "obstacle", "walls", or
  // empty when nothing is near; with the neighbour's id.
  std::string binding;
  int binding_id = -1;
  int rows = 0;  // barrier rows in the programme
};

SafetyResult barrier_filter(const SafetyProblem& problem, const BarrierParams& params);

}  // namespace robocoop::behaviours
