#include "robocoop/behaviours/safety/halfplane_qp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace robocoop::behaviours {

namespace {

// Row k normalised: |a| = 1 (a zero row becomes an empty one, a = 0).
HalfPlane normalised(const HalfPlane& h) {
  const double n = h.a.norm();
  if (!(n > 0.0)) return {Eigen::Vector2d::Zero(), h.b};
  return {h.a / n, h.b / n};
}

}  // namespace

std::optional<Eigen::Vector2d> closest_in_halfplanes(const Eigen::Vector2d& target,
                                                     std::span<const HalfPlane> rows,
                                                     double tolerance) {
  if (!target.allFinite()) return std::nullopt;
  Eigen::Vector2d u = target;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const HalfPlane hk = normalised(rows[k]);
    if (!std::isfinite(hk.b) || !hk.a.allFinite()) return std::nullopt;
    if (hk.a.isZero()) {
      if (hk.b > tolerance) return std::nullopt;
      continue;
    }
    if (hk.a.dot(u) >= hk.b - tolerance) continue;
    // On the boundary line of row k: u = base + t dir, the point nearest the target at t = 0.
    const Eigen::Vector2d dir(-hk.a.y(), hk.a.x());
    const Eigen::Vector2d base = target + (hk.b - hk.a.dot(target)) * hk.a;
    double lo = -std::numeric_limits<double>::infinity();
    double hi = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < k; ++j) {
      const HalfPlane hj = normalised(rows[j]);
      if (hj.a.isZero()) continue;
      // hj.a . (base + t dir) >= hj.b  <=>  t (hj.a . dir) >= hj.b - hj.a . base
      const double along = hj.a.dot(dir);
      const double need = hj.b - hj.a.dot(base);
      if (std::abs(along) < 1e-12) {
        if (need > tolerance) return std::nullopt;  // parallel, and the line is outside it
        continue;
      }
      if (along > 0.0) {
        lo = std::max(lo, need / along);
      } else {
        hi = std::min(hi, need / along);
      }
    }
    if (lo > hi + tolerance) return std::nullopt;
    const double t = std::clamp(0.0, lo, std::max(lo, hi));
    u = base + t * dir;
  }
  return u;
}

}  // namespace robocoop::behaviours
