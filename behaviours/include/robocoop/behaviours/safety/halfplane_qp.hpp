#pragma once
// The closest point to a target within an intersection of half-planes in the plane: the
// 2-variable programme a safety filter solves every control period (docs/safety.md).
//
//   minimise |u - target|^2  subject to  a_k . u >= b_k,  k = 1..m
//
// Solved exactly by the incremental method of Seidel's linear programming, as RVO2's
// linearProgram2 does for velocity obstacles (van den Berg et al., ISRR 2009): the constraints
// are taken in turn; while the current point satisfies the next one it stays, else the optimum
// of the programme so far plus that constraint lies on its boundary line, where a 1-variable
// programme over an interval (cut by the earlier constraints) finds it. O(m^2) in the worst
// case, allocation-free, a few hundred nanoseconds for the tens of rows of a robot.
#include <Eigen/Core>
#include <optional>
#include <span>

namespace robocoop::behaviours {

struct HalfPlane {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();  // a . u >= b; a need not be a unit vector
  double b = 0.0;
};

// The closest point to `target` satisfying every constraint, or none when they have no common
// point (within `tolerance`, on the normalised rows). Rows with a = 0 hold when b <= 0.
std::optional<Eigen::Vector2d> closest_in_halfplanes(const Eigen::Vector2d& target,
                                                     std::span<const HalfPlane> rows,
                                                     double tolerance = 1e-9);

}  // namespace robocoop::behaviours
