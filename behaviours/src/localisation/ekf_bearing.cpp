#include "robocoop/behaviours/localisation/ekf_bearing.hpp"

#include <cmath>

#include "robocoop/behaviours/models/unicycle.hpp"

namespace robocoop::behaviours {

namespace {

// sinc(h) = sin(h) / h and its derivative, with integrate_unicycle's series below 1e-4 (so that
// the Jacobians are those of the very function the mean goes through).
struct Sinc {
  double value;
  double slope;
};

Sinc sinc(double h) {
  if (std::abs(h) < 1e-4) return {1.0 - h * h / 6.0, -h / 3.0};
  const double s = std::sin(h) / h;
  return {s, (std::cos(h) - s) / h};
}

bool finite(const Eigen::Matrix3d& m) {
  return m.allFinite();
}

void symmetrise(Eigen::Matrix3d& m) {
  m = 0.5 * (m + m.transpose()).eval();
}

}  // namespace

UnicycleStepJacobians unicycle_step_jacobians(const Pose2& p, const Twist& u, double dt) {
  // x' = x + c cos(m), y' = y + c sin(m), theta' = theta + w dt, with the chord
  // c = v dt sinc(w dt / 2) and the mean heading m = theta + w dt / 2.
  const double half = 0.5 * u.w * dt;
  const Sinc s = sinc(half);
  const double chord = u.v * dt * s.value;
  const double mid = p.theta + half;
  const double c = std::cos(mid), sn = std::sin(mid);
  const double dchord_dw = u.v * dt * s.slope * 0.5 * dt;  // dc/dw; dm/dw = dt / 2
  UnicycleStepJacobians j;
  j.F << 1.0, 0.0, -chord * sn,  //
      0.0, 1.0, chord * c,       //
      0.0, 0.0, 1.0;
  j.G << dt * s.value * c, dchord_dw * c - chord * sn * 0.5 * dt,  //
      dt * s.value * sn, dchord_dw * sn + chord * c * 0.5 * dt,    //
      0.0, dt;
  return j;
}

EkfBearingLocaliser::EkfBearingLocaliser(const Eigen::Vector2d& landmark, const Pose2& initial,
                                         const EkfBearingParams& params)
    : landmark_(landmark), params_(params) {
  x_ << initial.x, initial.y, wrap_angle(initial.theta);
  const double sp = params.initial_position_std, sh = params.initial_heading_std;
  P_ = Eigen::Vector3d(sp * sp, sp * sp, sh * sh).asDiagonal();
}

EkfBearingStep EkfBearingLocaliser::step(const LandmarkSighting& s) {
  EkfBearingStep out;
  const double dt = params_.period;

  // Prediction: the exact unicycle step (the mean through integrate_unicycle itself, so that
  // with no measurements the filter is dead reckoning), P <- F P F^T + G diag(su^2, sw^2) G^T.
  out.odometry = std::isfinite(s.u) && std::isfinite(s.omega);
  if (std::isfinite(s.u)) last_odometry_.v = s.u;
  if (std::isfinite(s.omega)) last_odometry_.w = s.omega;
  const Twist odometry = last_odometry_;
  const UnicycleStepJacobians j = unicycle_step_jacobians(estimate(), odometry, dt);
  // Independent relative and absolute noise: the variances add.
  const double rel = params_.odometry_noise_std, base = params_.odometry_floor_std;
  const double su = std::hypot(rel * odometry.v, base);
  const double sw = std::hypot(rel * odometry.w, base);
  const Eigen::Matrix3d Q = j.G * Eigen::Vector2d(su * su, sw * sw).asDiagonal() * j.G.transpose();
  Eigen::Matrix3d P = j.F * P_ * j.F.transpose() + Q;
  symmetrise(P);
  const Pose2 next = integrate_unicycle(estimate(), odometry, dt);
  // An odometry too large to be usable (overflow) is no motion.
  if (finite(P) && std::isfinite(next.x) && std::isfinite(next.y) && std::isfinite(next.theta)) {
    x_ << next.x, next.y, next.theta;
    P_ = P;
  } else {
    out.odometry = false;
    last_odometry_ = {};
  }

  // Compass: h = theta, H = [0, 0, 1].
  if (std::isfinite(s.compass)) {
    const double r = params_.compass_noise_std * params_.compass_noise_std;
    out.compass = update({0.0, 0.0, 1.0}, wrap_angle(s.compass - x_(2)), r);
  }

  // Bearing: h = atan2(y_L - y, x_L - x) - theta,
  // H = [(y_L - y) / rho^2, -(x_L - x) / rho^2, -1].
  if (std::isfinite(s.bearing)) {
    const double dx = landmark_.x() - x_(0), dy = landmark_.y() - x_(1);
    const double rho2 = dx * dx + dy * dy;
    if (rho2 >= kMinRange * kMinRange) {
      const Eigen::RowVector3d H(dy / rho2, -dx / rho2, -1.0);
      const double nu = wrap_angle(s.bearing - (std::atan2(dy, dx) - x_(2)));
      const double r = params_.bearing_noise_std * params_.bearing_noise_std;
      const double S = (H * P_ * H.transpose())(0, 0) + r;
      // Chi-square gate (1 dof) on the normalised innovation nu^2 / S.
      out.gated = params_.gate > 0.0 && S > 0.0 && nu * nu > params_.gate * S;
      if (!out.gated) out.bearing = update(H, nu, r);
    }
  }
  return out;
}

bool EkfBearingLocaliser::update(const Eigen::RowVector3d& H, double nu, double r) {
  const double S = (H * P_ * H.transpose())(0, 0) + r;
  if (!(S > 0.0) || !std::isfinite(S) || !std::isfinite(nu)) return false;
  const Eigen::Vector3d K = P_ * H.transpose() / S;
  // Joseph form: symmetric positive semi-definite by construction, whatever K's rounding.
  const Eigen::Matrix3d A = Eigen::Matrix3d::Identity() - K * H;
  Eigen::Matrix3d P = A * P_ * A.transpose() + r * K * K.transpose();
  symmetrise(P);
  Eigen::Vector3d x = x_ + K * nu;
  x(2) = wrap_angle(x(2));
  if (!x.allFinite() || !finite(P)) return false;
  x_ = x;
  P_ = P;
  return true;
}

}  // namespace robocoop::behaviours
