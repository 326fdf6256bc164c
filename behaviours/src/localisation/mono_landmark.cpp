#include "robocoop/behaviours/localisation/mono_landmark.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "robocoop/behaviours/models/unicycle.hpp"

namespace robocoop::behaviours {

namespace {

DifferentiatorSpec spec(const MonoLandmarkParams& p, int order, std::optional<double> delay) {
  DifferentiatorSpec s;
  s.order = order;
  s.kappa = p.kappa;
  s.mu = p.mu;
  s.window = p.window;
  s.period = p.period;
  s.delay = delay;
  s.quadrature = p.quadrature;
  return s;
}

// The zero-order estimator matched to the first-order one: the minimal one with kappa + 1 and
// mu + 1. Integrating the first-order estimator by parts shows that it is that estimator's
// kernel applied to y' (docs/localisation.md), so it has the same delay and, applied to omega,
// it is exactly the estimate of theta' that alpha' would need: alpha' + omega then estimates the
// line of sight's rate phi' with no trace of the robot's own turning, whose ramps no low-degree
// polynomial follows. Every quantity is of the same instant, whatever kappa and mu.
DifferentiatorSpec zero_order_matched_to_rate(const MonoLandmarkParams& p) {
  DifferentiatorSpec s = spec(p, 0, std::nullopt);
  s.kappa = p.kappa + 1;
  s.mu = p.mu + 1;
  return s;
}

// The angle continued from the previous one (no 2 pi jumps), counting whole turns.
double unwrap(double angle, std::optional<double>& last, double& turns) {
  constexpr double two_pi = 2.0 * std::numbers::pi;
  if (last) {
    const double jump = angle - *last;
    if (jump > std::numbers::pi) turns -= two_pi;
    if (jump < -std::numbers::pi) turns += two_pi;
  }
  last = angle;
  return angle + turns;
}

bool finite(const LandmarkSighting& s) {
  return std::isfinite(s.u) && std::isfinite(s.omega) && std::isfinite(s.compass) &&
         std::isfinite(s.bearing);
}

Twist mean_input(const LandmarkSighting& a, const LandmarkSighting& b) {
  return {0.5 * (a.u + b.u), 0.5 * (a.omega + b.omega)};
}

}  // namespace

MonoLandmarkLocaliser::MonoLandmarkLocaliser(const Eigen::Vector2d& landmark,
                                             const MonoLandmarkParams& params)
    : landmark_(landmark),
      params_(params),
      alpha_rate_(spec(params, 1, std::nullopt)),
      alpha_(spec(params, 0, minimal_delay(1, params.kappa, params.mu))),
      theta_(spec(params, 0, minimal_delay(1, params.kappa, params.mu))),
      u_(spec(params, 0, minimal_delay(1, params.kappa, params.mu))),
      omega_(zero_order_matched_to_rate(params)) {
  delay_ = alpha_rate_.delay();
  double gain = 0.0;
  for (double w : alpha_rate_.weights()) gain += w * w;
  // Each fix counts as independent: consecutive alpha' estimates share most of their window,
  // but their errors do not add up, they telescope (the estimator's weights sum to 0, so the
  // sum of N consecutive ones weighs only the samples at the two ends), so N of them average
  // at least as well as N independent ones would.
  const double noise = params.bearing_noise_std * std::sqrt(gain);
  // The estimators' own bias (they are exact only on polynomials of degree n + 1) as a floor.
  rate_noise_ = std::hypot(noise, params.model_rate_std);
  delay_steps_ = static_cast<std::size_t>(std::ceil(delay_ / params.period - 1e-9));
}

MonoLandmarkStep MonoLandmarkLocaliser::step(const LandmarkSighting& raw) {
  MonoLandmarkStep out;
  const bool was_singular = singular_;
  if (!finite(raw)) {
    // Nothing to learn from this period: hold the estimate (no odometry to propagate it with).
    alpha_rate_.reset();
    alpha_.reset();
    theta_.reset();
    u_.reset();
    omega_.reset();
    recent_.clear();
    last_bearing_.reset();
    last_compass_.reset();
    singular_ = true;
    out.estimate = estimate_;
    out.singular = true;
    out.became_singular = !was_singular;
    return out;
  }
  LandmarkSighting s = raw;
  s.bearing = unwrap(raw.bearing, last_bearing_, bearing_turns_);
  s.compass = unwrap(raw.compass, last_compass_, compass_turns_);

  const std::optional<double> rate = alpha_rate_.push(s.bearing);
  const std::optional<double> alpha = alpha_.push(s.bearing);
  const std::optional<double> theta = theta_.push(s.compass);
  const std::optional<double> u = u_.push(s.u);
  const std::optional<double> omega = omega_.push(s.omega);
  const bool has_previous = !recent_.empty();
  const LandmarkSighting previous = has_previous ? recent_.back() : s;
  recent_.push_back(s);
  while (recent_.size() > delay_steps_ + 1) recent_.pop_front();

  bool fixed = false;
  if (rate && alpha && theta && u && omega && recent_.size() == delay_steps_ + 1) {
    const double lateral = *u * std::sin(*alpha);
    const double turning = *rate + *omega;
    if (std::abs(lateral) >= params_.min_lateral_speed && std::abs(turning) >= params_.min_rate) {
      // rho = lateral / turning. Once there is an estimate, the fix is linearised about the
      // estimate's distance r in the inverse distance q = turning / lateral, which the rate's
      // noise enters linearly: rho = r (2 - r q). Averaging such fixes is unbiased, where
      // averaging 1 / q itself is not; and each fix is weighed with the variance r predicts,
      // r^2 delta(q), rather than with its own rho^2 delta(q), which would favour the fixes
      // that came out short (docs/localisation.md). Linearised only near the estimate: it is
      // Newton's iteration for 1 / q, which diverges from r >= 2 / q.
      const double q = turning / lateral;
      double rho = 1.0 / q;
      double scale = rho;
      if (estimate_ && rate_noise_ > 0.0) {
        const double r = (landmark_ - Eigen::Vector2d(estimate_->x, estimate_->y)).norm();
        if (r > 0.0) {
          // A fix further than that is clamped to it: a bounded step toward it, which a run of
          // such fixes still takes all the way (r is then far off), rather than the raw 1 / q,
          // whose noise is neither symmetric nor bounded.
          scale = r;
          rho = r * (2.0 - std::clamp(r * q, 0.5, 1.5));
        }
      }
      if (std::isfinite(rho) && rho > 0.0) {
        const double sight = *alpha + *theta;
        Pose2 p{landmark_.x() - rho * std::cos(sight), landmark_.y() - rho * std::sin(sight),
                wrap_angle(*theta)};
        // Brought forward from t - d to t along the odometry: first the part of a period
        // between t - d and the sample after it, then whole periods, each with the mean of its
        // two samples' inputs. recent_[0] is at t - delay_steps_ period, recent_.back() at t.
        const double first = delay_ - static_cast<double>(delay_steps_ - 1) * params_.period;
        for (std::size_t j = 1; j < recent_.size(); ++j) {
          const double dt = j == 1 ? first : params_.period;
          p = integrate_unicycle(p, mean_input(recent_[j - 1], recent_[j]), dt);
        }
        p.theta = wrap_angle(s.compass);
        // The rate's error: the noise's, and the estimators' mismatch while the robot turns
        // (alpha' and omega then nearly cancel, each much larger than their sum).
        const double rate_std = std::hypot(rate_noise_, params_.model_rate_relative * *omega);
        const double fix_std = scale * scale * rate_std / std::abs(lateral);
        const double fix_var = fix_std * fix_std;
        if (estimate_ && has_previous && fix_var > 0.0) {
          const Pose2 dead =
              integrate_unicycle(*estimate_, mean_input(previous, s), params_.period);
          const double travel = params_.odometry_noise_std * std::abs(s.u) * params_.period;
          const double prior = variance_ + travel * travel + 1e-12;
          const double k = prior / (prior + fix_var);
          p.x = dead.x + k * (p.x - dead.x);
          p.y = dead.y + k * (p.y - dead.y);
          variance_ = (1.0 - k) * prior;
        } else {
          variance_ = fix_var;
        }
        estimate_ = p;
        fixed = true;
      }
    }
  }
  if (!fixed && estimate_ && has_previous) {
    // Singular (or not yet ready again): dead reckoning from the last estimate.
    Pose2 p = integrate_unicycle(*estimate_, mean_input(previous, s), params_.period);
    p.theta = wrap_angle(s.compass);
    estimate_ = p;
    const double travel = params_.odometry_noise_std * std::abs(s.u) * params_.period;
    variance_ += travel * travel;
  }
  singular_ = !fixed;
  out.estimate = estimate_;
  out.singular = singular_;
  out.became_singular = singular_ && !was_singular;
  return out;
}

}  // namespace robocoop::behaviours
