#pragma once
// The `ekf-bearing` localisation baseline: an extended Kalman filter on the state (x, y, theta)
// with the same sensors as `mono-landmark` (one landmark's bearing alpha, a compass, odometry
// u and omega), so that the seed's algebraic estimator is compared with the textbook filter.
//
//   prediction: the exact unicycle step over one period with the period's odometry (as
//     integrate_unicycle: an arc, or a straight line for omega ~ 0), linearised by its
//     Jacobians F (wrt the state) and G (wrt (u, omega)); P <- F P F^T + G diag(su^2, sw^2) G^T;
//   compass:  h = theta, H = [0, 0, 1];
//   bearing:  h = atan2(y_L - y, x_L - x) - theta,
//             H = [(y_L - y) / rho^2, -(x_L - x) / rho^2, -1]   (REFERENCES.md);
//   innovations wrapped to (-pi, pi], covariance updated in Joseph form and symmetrised.
//
// Unlike mono-landmark it needs an initial pose: like dead reckoning (`odometry`), the baseline
// starts from the robot's true start (with initial_*_std 0 the filter is sure of it). A bearing
// alone does not fix the range: the position is observable only while the robot moves across
// the line of sight (the same singularity, u sin(alpha) = 0, as mono-landmark's); there the
// filter leans on the odometry and its covariance grows along the line of sight.
#include <Eigen/Core>

#include "robocoop/behaviours/localisation/mono_landmark.hpp"  // LandmarkSighting
#include "robocoop/behaviours/pose.hpp"

namespace robocoop::behaviours {

struct EkfBearingParams {
  double period = 0.02;              // s, one step per control period
  double bearing_noise_std = 0.005;  // rad
  double compass_noise_std = 0.005;  // rad
  // Odometry noise: u (1 + n_u), omega (1 + n_w) with n ~ N(0, odometry_noise_std^2) each
  // period, plus an absolute floor (m/s and rad/s) so that a stopped robot still has process
  // noise; the two are independent, so their variances add:
  //   s_u^2 = (odometry_noise_std |u|)^2 + odometry_floor_std^2, likewise s_w.
  double odometry_noise_std = 0.01;   // relative
  double odometry_floor_std = 1e-3;   // absolute
  double initial_position_std = 0.0;  // m, per axis
  double initial_heading_std = 0.0;   // rad
  // Mahalanobis gate on the bearing innovation: nu^2 / S above it (chi-square, 1 dof; e.g.
  // 6.63 for 1 %) rejects the sighting as an outlier. 0: no gate.
  double gate = 0.0;
};

// The exact unicycle step's Jacobians at (p, u) over dt (of integrate_unicycle's result).
struct UnicycleStepJacobians {
  Eigen::Matrix3d F;              // d(x', y', theta') / d(x, y, theta)
  Eigen::Matrix<double, 3, 2> G;  // d(x', y', theta') / d(u, omega)
};
UnicycleStepJacobians unicycle_step_jacobians(const Pose2& p, const Twist& u, double dt);

// What one step did (for tests and event records).
struct EkfBearingStep {
  bool odometry = false;  // this period's odometry was finite (otherwise the last was reused)
  bool compass = false;   // the compass update was applied
  bool bearing = false;   // the bearing update was applied
  bool gated = false;     // the bearing was finite but rejected by the gate
};

class EkfBearingLocaliser {
 public:
  // Below this range (m) the bearing is not used: the landmark is on top of the robot, where
  // the bearing is undefined and H ~ 1/rho unbounded.
  static constexpr double kMinRange = 0.01;

  // `initial` is the pose at the start of the first step's period.
  EkfBearingLocaliser(const Eigen::Vector2d& landmark, const Pose2& initial,
                      const EkfBearingParams& params);

  // One period: s.u and s.omega are the odometry over the period that ended, s.compass and
  // s.bearing the measurements at its end. A non-finite value means that measurement is absent
  // this period: a missing u or omega is taken to be the last finite one (the input rarely
  // jumps within a period; holding the pose instead would lose the motion while P claims
  // it is known), 0 before any; a missing compass or bearing is no update.
  EkfBearingStep step(const LandmarkSighting& s);

  Pose2 estimate() const { return {x_(0), x_(1), x_(2)}; }
  const Eigen::Matrix3d& covariance() const { return P_; }

 private:
  // The scalar update x += K nu, P = (I - K H) P (I - K H)^T + K r K^T (Joseph form); false,
  // nothing changed, when S = H P H^T + r or the result is not finite.
  bool update(const Eigen::RowVector3d& H, double nu, double r);

  Eigen::Vector2d landmark_;
  EkfBearingParams params_;
  Eigen::Vector3d x_;  // (x, y, theta), theta in (-pi, pi]
  Eigen::Matrix3d P_;
  Twist last_odometry_;  // the last finite u and omega
};

}  // namespace robocoop::behaviours
