#include "robocoop/behaviours/localisation/landmark_seek.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace robocoop::behaviours {

bool blocked_ahead(std::span<const double> ranges, double angle_min, double increment,
                   double distance, double half_width) {
  for (std::size_t k = 0; k < ranges.size(); ++k) {
    const double angle = wrap_angle(angle_min + static_cast<double>(k) * increment);
    if (std::abs(angle) <= half_width && ranges[k] > 0.0 && ranges[k] < distance) return true;
  }
  return false;
}

Twist LandmarkSeek::command(double bearing, bool blocked, const MotionLimits& limits) {
  if (!std::isfinite(bearing)) return {};
  constexpr double half_pi = std::numbers::pi / 2;
  const double a = wrap_angle(bearing);
  if (side_ == 0) side_ = a >= 0.0 ? 1 : -1;
  if (!params_.turns_in_place) {
    // A car blocked ahead backs away straight, for a while, then circles the other way (it
    // cannot turn round where it is, and standing still it would stay blocked).
    if (blocked && reversing_ == 0) {
      side_ = -side_;
      reversing_ = kReverseCommands;
    }
    if (reversing_ > 0) {
      --reversing_;
      return {-std::min(params_.speed, limits.v_max), 0.0};
    }
  }
  if (blocked && !turning_) {
    // Circle the other way: the obstacle is then behind.
    side_ = -side_;
    turning_ = true;
  }
  // alpha' = phi' - omega: turning at omega = k (alpha - target) takes alpha to the target.
  const double offset = wrap_angle(a - side_ * half_pi);
  const double w = std::clamp(params_.turn_gain * offset, -0.5 * limits.w_max, 0.5 * limits.w_max);
  // Hysteresis: start driving once well aligned, turn in place again only when far off.
  if (turning_ && std::abs(offset) <= 0.5 * params_.aligned) turning_ = false;
  if (!turning_ && std::abs(offset) > params_.aligned * 3.0) turning_ = true;
  if (blocked || (turning_ && params_.turns_in_place)) return {0.0, w};
  return {std::min(params_.speed, limits.v_max), w};
}

}  // namespace robocoop::behaviours
