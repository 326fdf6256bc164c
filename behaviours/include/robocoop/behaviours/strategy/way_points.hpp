#pragma once
// Where a strategy may send a robot for a while (docs/strategy.md): a point that is free — the
// robot's range scan sees nothing before it, no neighbour as heard is near it — to the right of
// its way when it is stuck (the right-hand rule of deadlocks), back from a neighbour it gives
// way to, or beside a better-placed neighbour it cooperates with (never that neighbour's own
// position). Plain values in, a point out; the strategy's primitives (interactions/) call them.
#include <Eigen/Core>
#include <optional>
#include <span>

#include "robocoop/behaviours/pose.hpp"

namespace robocoop::behaviours {

// What the robot knows around it: its estimate, its last scan (beam k at angle_min + k
// angle_increment in its frame; a beam that returns nothing reads range_max), its neighbours.
struct Surroundings {
  Pose2 pose;
  double radius = 0.2;
  std::span<const double> ranges;
  double angle_min = 0.0;
  double angle_increment = 0.0;
  double range_max = 0.0;
  struct Neighbour {
    Eigen::Vector2d position;
    double radius;
  };
  std::span<const Neighbour> neighbours;
};

// Whether the robot could stand at `q`, `margin` clear of everything it knows of, and get
// there in a straight line: no neighbour within the radii and the margin of q, and no beam
// across the disc swept on the way returning before it (a beam that returns nothing within
// range reads as free, however far q is).
bool is_free(const Surroundings& s, const Eigen::Vector2d& q, double margin);

// Whether a beam of the scan shows something within `reach` of the robot, `half_angle` either
// side of the direction `toward` (world frame).
bool scan_blocked(const Surroundings& s, double toward, double half_angle, double reach);

// The first free point at `distance`, in the direction `base` (a world angle) turned by each of
// `turns` in order (rad, counter-clockwise positive); none when none is free.
std::optional<Eigen::Vector2d> first_free(const Surroundings& s, double base,
                                          std::span<const double> turns, double distance,
                                          double margin);

}  // namespace robocoop::behaviours
