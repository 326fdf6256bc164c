#pragma once
// Localisation with one landmark (`localisation: { method: mono-landmark }`), the seed's
// Theorem 1 (Sert, Perruquetti, Kokosy): from the landmark's bearing alpha (its direction in the
// robot's frame), the compass theta and the odometry (u, omega),
//   the line of sight phi = alpha + theta turns at phi' = u sin(alpha) / rho, so
//   rho = u sin(alpha) / (alpha' + omega),
//   x = x_L - rho cos(alpha + theta),  y = y_L - rho sin(alpha + theta).
// alpha' comes from the first-order algebraic differentiator; u, omega, theta and alpha from
// zero-order ones at the same delay, so that all are of the same instant t - d. The position
// found for t - d is brought forward to t with the odometry of the last d seconds. Near the
// singularity (u sin(alpha) ~ 0: stopped, or moving along the line of sight; the relative error
// of rho is -delta(alpha')/(alpha' + omega)) the estimate is not computed: the last one is
// propagated with the odometry instead, and the step reports it. No initial pose is given: until
// a first non-singular instant there is no estimate at all. docs/localisation.md.
#include <Eigen/Core>
#include <cmath>
#include <deque>
#include <optional>

#include "robocoop/behaviours/localisation/algebraic_differentiator.hpp"
#include "robocoop/behaviours/pose.hpp"

namespace robocoop::behaviours {

struct MonoLandmarkParams {
  double window = 0.3;   // T, s, of every differentiator
  double period = 0.02;  // s, one sample per control period
  int kappa = 0;         // of the differentiators (delay xi T, xi = (kappa + 2)/(kappa + mu + 4))
  int mu = 0;
  Quadrature quadrature = Quadrature::trapezoidal;
  // Singular when |u sin(alpha)| is below this (m/s) or |alpha' + omega| below min_rate (rad/s).
  double min_lateral_speed = 0.02;
  double min_rate = 0.001;
  // The sensors' noise, as their specifications give it: each fix is weighed against the
  // odometry-propagated estimate by their variances (a scalar Kalman update of the position):
  // a fix's radial error is rho delta(alpha') / |alpha' + omega|, and delta(alpha') has the
  // differentiator's noise gain times the bearing's noise. 0, 0 and 0 (model_rate_std): every fix
  // is taken as is.
  double bearing_noise_std = 0.0;   // rad
  double odometry_noise_std = 0.0;  // relative
  // What the alpha' estimate may be off by beyond the noise, the estimators being exact only on
  // polynomials (rad/s): a floor under each fix's variance, so that no single fix is taken as
  // exact. 0: fixes of noise-free sensors are taken as they are.
  double model_rate_std = 0.0;
  // ... and, relative to the turn rate omega, what alpha' + omega may be off by while the robot
  // turns: the two nearly cancel, and the discrete estimators match only to a few percent.
  double model_rate_relative = 0.0;
};

// One period's measurements.
struct LandmarkSighting {
  double u = 0.0;        // m/s, odometry
  double omega = 0.0;    // rad/s, odometry
  double compass = 0.0;  // rad
  double bearing = 0.0;  // rad, the landmark's direction in the robot's frame
};

struct MonoLandmarkStep {
  std::optional<Pose2> estimate;  // at the time of the sighting
  bool singular = false;          // this period's fix was not computed (held and propagated)
  bool became_singular = false;   // ... and the previous one was (for the event record)
};

class MonoLandmarkLocaliser {
 public:
  MonoLandmarkLocaliser(const Eigen::Vector2d& landmark, const MonoLandmarkParams& params);

  // One period: the sighting of now. Non-finite measurements count as a singular period.
  MonoLandmarkStep step(const LandmarkSighting& s);

  double delay() const { return delay_; }  // s, d
  const std::optional<Pose2>& estimate() const { return estimate_; }
  // The standard deviation of the estimate's position per axis, as the fixes' weighting
  // tracks it (m); 0 with no noise given (docs/localisation.md).
  double position_std() const { return std::sqrt(variance_); }

 private:
  Eigen::Vector2d landmark_;
  MonoLandmarkParams params_;
  AlgebraicDifferentiator alpha_rate_;
  AlgebraicDifferentiator alpha_, theta_, u_, omega_;
  double delay_ = 0.0;
  std::size_t delay_steps_ = 0;
  // Continuous (unwrapped) bearing and heading: the differentiators see no 2 pi jumps.
  std::optional<double> last_bearing_, last_compass_;
  double bearing_turns_ = 0.0, compass_turns_ = 0.0;
  std::deque<LandmarkSighting> recent_;  // the last delay_steps_ sightings, oldest first
  std::optional<Pose2> estimate_;
  double variance_ = 0.0;    // m^2, of the estimate's position (per axis)
  double rate_noise_ = 0.0;  // rad/s, of the alpha' estimate
  bool singular_ = false;
};

}  // namespace robocoop::behaviours
