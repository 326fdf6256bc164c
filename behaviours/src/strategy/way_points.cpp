#include "robocoop/behaviours/strategy/way_points.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace robocoop::behaviours {

namespace {

// The nearest return of the beams within `half` of `direction` (world angle); infinity when
// none returns (nothing seen within range: free, as far as the robot knows).
double nearest_return(const Surroundings& s, double direction, double half) {
  double nearest = std::numeric_limits<double>::infinity();
  if (s.ranges.empty() || !(s.angle_increment > 0.0)) return nearest;
  for (std::size_t k = 0; k < s.ranges.size(); ++k) {
    const double beam = s.pose.theta + s.angle_min + static_cast<double>(k) * s.angle_increment;
    if (std::abs(wrap_angle(beam - direction)) > half) continue;
    const double r = s.ranges[k];
    if (std::isfinite(r) && r < s.range_max) nearest = std::min(nearest, r);
  }
  return nearest;
}

}  // namespace

bool scan_blocked(const Surroundings& s, double toward, double half_angle, double reach) {
  return nearest_return(s, toward, half_angle) < reach;
}

bool is_free(const Surroundings& s, const Eigen::Vector2d& q, double margin) {
  const Eigen::Vector2d at(s.pose.x, s.pose.y);
  for (const Surroundings::Neighbour& n : s.neighbours)
    if ((n.position - q).norm() < s.radius + n.radius + margin) return false;
  const Eigen::Vector2d to = q - at;
  const double d = to.norm();
  if (d < 1e-9) return true;
  // The beams across the robot's width on the way there, and a little more at q.
  const double reach = d + s.radius + margin;
  // At least the beam nearest the way (a far point's cone may fall between two beams).
  const double half = std::max(std::atan2(s.radius + margin, std::max(d, s.radius + margin)),
                               0.5 * s.angle_increment + 1e-9);
  return nearest_return(s, std::atan2(to.y(), to.x()), half) >= reach;
}

std::optional<Eigen::Vector2d> first_free(const Surroundings& s, double base,
                                          std::span<const double> turns, double distance,
                                          double margin) {
  const Eigen::Vector2d at(s.pose.x, s.pose.y);
  for (const double turn : turns) {
    const double a = base + turn;
    const Eigen::Vector2d q = at + distance * Eigen::Vector2d(std::cos(a), std::sin(a));
    if (is_free(s, q, margin)) return q;
  }
  return std::nullopt;
}

}  // namespace robocoop::behaviours
