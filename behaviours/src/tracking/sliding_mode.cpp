#include "robocoop/behaviours/tracking/sliding_mode.hpp"

#include <algorithm>
#include <cmath>

namespace robocoop::behaviours {

namespace {

double sat(double x) {
  return std::clamp(x, -1.0, 1.0);
}

bool finite(const TrackingError& e) {
  return std::isfinite(e.e1) && std::isfinite(e.e2) && std::isfinite(e.e3);
}

}  // namespace

Twist sliding_mode_switching(const SlidingSurface& s, const TrackingError& e,
                             const SlidingModeGains& g) {
  const double mv = g.switching_v * sat(s.v / g.layer_v);
  const double mw = g.switching_w * sat(s.w / g.layer_w);
  // -(G B)^-1 = [[1, e2], [0, 1]].
  return {mv + e.e2 * mw, mw};
}

SlidingSurface advance_sliding_surface(const SlidingSurface& s, const TrackingError& before,
                                       const TrackingError& now, const Twist& ref,
                                       const Twist& u0, double dt) {
  // G (f + B u0): rows 1 and 3 of the error dynamics.
  const double rate_v = ref.v * std::cos(before.e3) - u0.v + before.e2 * u0.w;
  const double rate_w = ref.w - u0.w;
  return {s.v + (now.e1 - before.e1) - rate_v * dt,
          s.w + wrap_angle(now.e3 - before.e3) - rate_w * dt};
}

Twist SlidingModeTracker::control(const TrackingError& e, const Twist& ref, const Twist& applied,
                                  const MotionLimits& limits, double dt) {
  if (!finite(e) || !std::isfinite(ref.v) || !std::isfinite(ref.w)) {
    started_ = false;
    return {};
  }
  if (started_ && dt > 0.0 && std::isfinite(applied.v) && std::isfinite(applied.w)) {
    const Twist nominal_applied{applied.v - last_switching_.v, applied.w - last_switching_.w};
    const SlidingSurface next =
        advance_sliding_surface(s_, last_error_, e, last_reference_, nominal_applied, dt);
    const bool jumped =
        std::abs(next.v - s_.v) > kJumpV || std::abs(next.w - s_.w) > kJumpW;
    s_ = jumped ? SlidingSurface{} : next;
  } else {
    s_ = {};
  }
  started_ = true;
  const Twist u0 = kanayama_control(e, ref, nominal_);
  const Twist u1 = sliding_mode_switching(s_, e, gains_);
  const Twist u = clamp_twist({u0.v + u1.v, u0.w + u1.w}, limits);
  last_error_ = e;
  last_reference_ = ref;
  last_switching_ = u1;
  return u;
}

}  // namespace robocoop::behaviours
