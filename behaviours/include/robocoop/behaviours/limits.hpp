#pragma once
// Bounds on a robot's inputs and their rates (DESIGN.md §6 `limits`).
#include <algorithm>

#include "robocoop/behaviours/pose.hpp"

namespace robocoop::behaviours {

struct MotionLimits {
  double v_max = 0.5;   // m/s, |v|
  double w_max = 1.5;   // rad/s, |w|
  double a_max = 0.5;   // m/s^2, |dv/dt|
  double dw_max = 3.0;  // rad/s^2, |dw/dt|
};

// `wanted` with |v| <= v_max and |w| <= w_max.
inline Twist clamp_twist(const Twist& wanted, const MotionLimits& lim) {
  return {std::clamp(wanted.v, -lim.v_max, lim.v_max), std::clamp(wanted.w, -lim.w_max, lim.w_max)};
}

// The command closest to `wanted` that stays within the bounds and within one control period's
// worth of acceleration from `previous`.
inline Twist limit_twist(const Twist& wanted, const Twist& previous, const MotionLimits& lim,
                         double dt) {
  const double v = std::clamp(wanted.v, previous.v - lim.a_max * dt, previous.v + lim.a_max * dt);
  const double w = std::clamp(wanted.w, previous.w - lim.dw_max * dt, previous.w + lim.dw_max * dt);
  return clamp_twist({v, w}, lim);
}

}  // namespace robocoop::behaviours
