#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "robocoop/behaviours/localisation/ekf_bearing.hpp"
#include "robocoop/behaviours/models/unicycle.hpp"

namespace robocoop::behaviours {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDt = 0.02;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
const Eigen::Vector2d kLandmark(10.0, 25.0);

double bearing_of(const Pose2& p) {
  return wrap_angle(std::atan2(kLandmark.y() - p.y, kLandmark.x() - p.x) - p.theta);
}

// No measurement but the odometry.
LandmarkSighting odometry_only(const Twist& u) {
  return {u.v, u.w, kNaN, kNaN};
}

// P symmetric, finite and positive semi-definite (to rounding).
void expect_covariance_sound(const Eigen::Matrix3d& P) {
  ASSERT_TRUE(P.allFinite());
  EXPECT_EQ((P - P.transpose()).norm(), 0.0);
  const Eigen::Vector3d eig = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(P).eigenvalues();
  EXPECT_GE(eig.minCoeff(), -1e-12 * std::max(1.0, eig.maxCoeff()));
}

// The simulated sensors: angles with additive noise, odometry u + n with
// n ~ N(0, (relative |u|)^2 + floor^2) each period (the filter's own model).
struct SensorNoise {
  double angle = 0.0;           // rad, bearing and compass
  double odometry_rel = 0.0;    // relative
  double odometry_floor = 0.0;  // absolute
  Twist scale_error{0.0, 0.0};  // systematic, relative (a wheel calibration error)
};

struct Trial {
  std::vector<double> error;    // EKF position error per step, m
  std::vector<double> dead;     // dead reckoning's (same odometry, true start), m
  std::vector<double> heading;  // EKF heading error, wrapped, rad
  std::vector<double> nees;     // e^T P_xy^-1 e of the position
  bool finite = true;
};

double rms(const std::vector<double>& v, std::size_t from = 0) {
  double sum = 0.0;
  for (std::size_t k = from; k < v.size(); ++k) sum += v[k] * v[k];
  return std::sqrt(sum / static_cast<double>(v.size() - from));
}

double worst(const std::vector<double>& v, std::size_t from = 0) {
  double w = 0.0;
  for (std::size_t k = from; k < v.size(); ++k) w = std::max(w, v[k]);
  return w;
}

// The true robot drives from `start` with constant input `u` (exact unicycle steps); the filter
// starts from `initial` and sees each period's odometry and the measurements at its end.
Trial simulate(const Pose2& start, const Pose2& initial, const Twist& u, double seconds,
               const EkfBearingParams& params, const SensorNoise& noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  EkfBearingLocaliser ekf(kLandmark, initial, params);
  Pose2 truth = start, dead = start;
  Trial t;
  const int steps = static_cast<int>(std::lround(seconds / kDt));
  for (int k = 0; k < steps; ++k) {
    truth = integrate_unicycle(truth, u, kDt);
    const Twist odo{u.v * (1.0 + noise.scale_error.v) +
                        std::hypot(noise.odometry_rel * u.v, noise.odometry_floor) * n01(rng),
                    u.w * (1.0 + noise.scale_error.w) +
                        std::hypot(noise.odometry_rel * u.w, noise.odometry_floor) * n01(rng)};
    dead = integrate_unicycle(dead, odo, kDt);
    const double compass = wrap_angle(truth.theta + noise.angle * n01(rng));
    const double bearing = wrap_angle(bearing_of(truth) + noise.angle * n01(rng));
    ekf.step({odo.v, odo.w, compass, bearing});
    const Pose2 e = ekf.estimate();
    const Eigen::Matrix3d& P = ekf.covariance();
    t.finite = t.finite && std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.theta) &&
               P.allFinite();
    const Eigen::Vector2d err(e.x - truth.x, e.y - truth.y);
    t.error.push_back(err.norm());
    t.dead.push_back(std::hypot(dead.x - truth.x, dead.y - truth.y));
    t.heading.push_back(wrap_angle(e.theta - truth.theta));
    t.nees.push_back(err.dot(P.topLeftCorner<2, 2>().ldlt().solve(err)));
  }
  return t;
}

// 1. No measurement: the filter's mean is dead reckoning, step for step.
TEST(EkfBearing, PredictionAloneIsExactDeadReckoning) {
  for (const Twist u : {Twist{0.4, 0.3}, Twist{0.6, 0.0}, Twist{-0.3, -1.1}}) {
    const Pose2 start{2.0, -1.0, 2.9};
    EkfBearingLocaliser ekf(kLandmark, start, {});
    Pose2 dead = start;
    double worst_error = 0.0, last_trace = 0.0;
    bool trace_grows = true;
    for (int k = 0; k < 2000; ++k) {
      const EkfBearingStep r = ekf.step(odometry_only(u));
      ASSERT_TRUE(r.odometry);
      ASSERT_FALSE(r.compass || r.bearing);
      dead = integrate_unicycle(dead, u, kDt);
      const Pose2 e = ekf.estimate();
      worst_error = std::max({worst_error, std::abs(e.x - dead.x), std::abs(e.y - dead.y),
                              std::abs(wrap_angle(e.theta - dead.theta))});
      const double trace = ekf.covariance().trace();
      trace_grows = trace_grows && trace > last_trace;
      last_trace = trace;
    }
    EXPECT_LT(worst_error, 1e-12) << u.v << " " << u.w;
    EXPECT_TRUE(trace_grows);  // nothing but process noise
    expect_covariance_sound(ekf.covariance());
  }
}

// 2. F and G against central differences of integrate_unicycle, on arcs, lines, near-lines
// (the sinc series branch), backwards and across theta = pi.
TEST(EkfBearing, JacobiansMatchFiniteDifferences) {
  const double h = 1e-6;
  const Pose2 poses[] = {{1.0, 2.0, 0.3}, {-3.0, 0.5, 3.1}, {0.0, 0.0, -2.0}};
  const Twist inputs[] = {{0.4, 0.2}, {0.6, 0.0}, {0.5, 2e-3}, {-0.3, -1.5}, {0.0, 0.8}};
  for (const double dt : {0.02, 0.5}) {
    for (const Pose2& p : poses) {
      for (const Twist& u : inputs) {
        const UnicycleStepJacobians j = unicycle_step_jacobians(p, u, dt);
        auto diff = [&](const Pose2& a, const Pose2& b) -> Eigen::Vector3d {
          return Eigen::Vector3d(a.x - b.x, a.y - b.y, wrap_angle(a.theta - b.theta)) / (2 * h);
        };
        Eigen::Matrix3d F;
        F.col(0) = diff(integrate_unicycle({p.x + h, p.y, p.theta}, u, dt),
                        integrate_unicycle({p.x - h, p.y, p.theta}, u, dt));
        F.col(1) = diff(integrate_unicycle({p.x, p.y + h, p.theta}, u, dt),
                        integrate_unicycle({p.x, p.y - h, p.theta}, u, dt));
        F.col(2) = diff(integrate_unicycle({p.x, p.y, p.theta + h}, u, dt),
                        integrate_unicycle({p.x, p.y, p.theta - h}, u, dt));
        Eigen::Matrix<double, 3, 2> G;
        G.col(0) = diff(integrate_unicycle(p, {u.v + h, u.w}, dt),
                        integrate_unicycle(p, {u.v - h, u.w}, dt));
        G.col(1) = diff(integrate_unicycle(p, {u.v, u.w + h}, dt),
                        integrate_unicycle(p, {u.v, u.w - h}, dt));
        EXPECT_LT((F - j.F).cwiseAbs().maxCoeff(), 1e-6) << p.theta << " " << u.v << " " << u.w;
        EXPECT_LT((G - j.G).cwiseAbs().maxCoeff(), 1e-6) << p.theta << " " << u.v << " " << u.w;
      }
    }
  }
  // A genuine check, not two zeros: on an arc G's omega column has all three terms.
  const UnicycleStepJacobians j = unicycle_step_jacobians({0, 0, 0.3}, {0.4, 0.2}, 0.5);
  EXPECT_GT(j.G.col(1).cwiseAbs().minCoeff(), 1e-3);
}

// 3. Exact measurements and odometry, 0.5 m off at the start: the error dies out.
TEST(EkfBearing, NoiseFreeConvergesFromAWrongStart) {
  EkfBearingParams params;
  params.initial_position_std = 0.5;
  const Pose2 start{8.0, 22.0, 0.4};  // a 2 m circle 1 to 5 m from the landmark
  const Pose2 initial{start.x + 0.3, start.y - 0.4, start.theta};
  const Trial t = simulate(start, initial, {0.4, 0.2}, 60.0, params, {}, 1);
  ASSERT_TRUE(t.finite);
  EXPECT_GT(t.error.front(), 0.1);                         // one bearing does not fix the range
  EXPECT_LT(worst(t.error, t.error.size() - 1000), 1e-3);  // the last 20 s
  EXPECT_LT(worst(t.heading, t.heading.size() - 1000), 1e-4);
}

// 4. The noise on 60 s drives 5 to 10 m from the landmark, RMS over 20 seeds (one
// seed's dead reckoning may be lucky): millimetres, half dead reckoning's error with the same
// odometry, and a fifth of it once the odometry is also biased.
TEST(EkfBearing, NoisyDriveBeatsDeadReckoning) {
  EkfBearingParams params;
  params.bearing_noise_std = 0.002;
  params.compass_noise_std = 0.002;
  params.odometry_noise_std = 0.005;
  SensorNoise white;
  white.angle = 0.002;
  white.odometry_rel = 0.005;
  // Plus a 0.5 % calibration error (u 0.5 % long, omega 0.5 % short) unknown to the filter.
  SensorNoise biased = white;
  biased.scale_error = {0.005, -0.005};
  const Pose2 start{5.0, 20.0, 0.4};
  const int seeds = 20;
  double ekf_white = 0.0, dead_white = 0.0, ekf_biased = 0.0, dead_biased = 0.0;
  for (int seed = 0; seed < seeds; ++seed) {
    const Trial w = simulate(start, start, {0.4, 0.2}, 60.0, params, white, 100 + seed);
    const Trial b = simulate(start, start, {0.4, 0.2}, 60.0, params, biased, 100 + seed);
    ASSERT_TRUE(w.finite && b.finite);
    ekf_white += std::pow(rms(w.error), 2) / seeds;
    dead_white += std::pow(rms(w.dead), 2) / seeds;
    ekf_biased += std::pow(rms(b.error), 2) / seeds;
    dead_biased += std::pow(rms(b.dead), 2) / seeds;
  }
  ekf_white = std::sqrt(ekf_white), dead_white = std::sqrt(dead_white);
  ekf_biased = std::sqrt(ekf_biased), dead_biased = std::sqrt(dead_biased);
  // White noise: dead reckoning drifts as sqrt(t) only, a few mm in a minute.
  EXPECT_LT(ekf_white, 0.1);
  EXPECT_LT(ekf_white, 0.7 * dead_white);  // measured 0.47
  // Biased: dead reckoning drifts as t, the bearings hold the filter to about a centimetre.
  EXPECT_LT(ekf_biased, 0.1);
  EXPECT_LT(ekf_biased, 0.3 * dead_biased);  // measured 0.17
  // Measured: 1.3 vs 2.5 mm, 13 vs 78 mm (in the XML report: --gtest_output=xml).
  RecordProperty("ekf_rmse_white_mm", std::to_string(1e3 * ekf_white));
  RecordProperty("dead_rmse_white_mm", std::to_string(1e3 * dead_white));
  RecordProperty("ekf_rmse_biased_mm", std::to_string(1e3 * ekf_biased));
  RecordProperty("dead_rmse_biased_mm", std::to_string(1e3 * dead_biased));
}

// 5. Consistency: the position NEES averaged over 50 seeds and the last 40 s of 60 s drives,
// the initial estimate drawn from the filter's own prior and the sensors' noise from its own
// model, is near its expected value 2 (dofs).
TEST(EkfBearing, PositionNeesIsConsistent) {
  EkfBearingParams params;
  params.bearing_noise_std = 0.005;
  params.compass_noise_std = 0.005;
  params.odometry_noise_std = 0.01;
  params.initial_position_std = 0.3;
  params.initial_heading_std = 0.05;
  SensorNoise noise;
  noise.angle = 0.005;
  noise.odometry_rel = params.odometry_noise_std;
  noise.odometry_floor = params.odometry_floor_std;
  const Pose2 start{5.0, 20.0, 0.4};
  const int seeds = 50;
  double sum = 0.0;
  int count = 0;
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937 rng(1000 + seed);
    std::normal_distribution<double> n01(0.0, 1.0);
    const Pose2 initial{start.x + params.initial_position_std * n01(rng),
                        start.y + params.initial_position_std * n01(rng),
                        start.theta + params.initial_heading_std * n01(rng)};
    const Trial t = simulate(start, initial, {0.4, 0.2}, 60.0, params, noise, 2000 + seed);
    ASSERT_TRUE(t.finite);
    for (std::size_t k = 1000; k < t.nees.size(); ++k, ++count) sum += t.nees[k];
  }
  const double nees = sum / count;
  // Measured 1.81 here, 1.88 to 2.31 for other blocks of 50 seeds.
  EXPECT_GT(nees, 0.5 * 2.0);
  EXPECT_LT(nees, 1.5 * 2.0);
  RecordProperty("position_nees", std::to_string(nees));
}

// 6a. Driving straight through the landmark: the bearing is skipped while on top of it.
TEST(EkfBearing, OnTopOfTheLandmarkNeverNaN) {
  EkfBearingLocaliser ekf(kLandmark, {kLandmark.x(), kLandmark.y(), 0.7}, {});
  const EkfBearingStep r = ekf.step({0.0, 0.0, 0.7, 0.0});  // atan2(0, 0): meaningless
  EXPECT_FALSE(r.bearing);
  EXPECT_TRUE(r.compass);
  EXPECT_NEAR(ekf.estimate().x, kLandmark.x(), 1e-12);
  EXPECT_NEAR(ekf.estimate().y, kLandmark.y(), 1e-12);

  Pose2 truth{kLandmark.x() - 2.0, kLandmark.y(), 0.0};
  EkfBearingLocaliser through(kLandmark, truth, {});
  int skipped = 0;
  for (int k = 0; k < 250; ++k) {  // 4 m at 0.8 m/s: through the landmark at k = 125
    truth = integrate_unicycle(truth, {0.8, 0.0}, kDt);
    const EkfBearingStep s = through.step({0.8, 0.0, truth.theta, bearing_of(truth)});
    skipped += !s.bearing;
    const Pose2 e = through.estimate();
    ASSERT_TRUE(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.theta)) << k;
    EXPECT_LT(std::hypot(e.x - truth.x, e.y - truth.y), 0.01) << k;
  }
  EXPECT_GE(skipped, 1);
  expect_covariance_sound(through.covariance());
}

// 6b. Stopped for an hour with measurements: P stays sound (the range grows with the floor's
// noise only, the bearing direction stays fixed).
TEST(EkfBearing, StoppedForAnHour) {
  const Pose2 p{4.0, 21.0, -0.5};
  EkfBearingLocaliser ekf(kLandmark, p, {});
  for (int k = 0; k < 180000; ++k) ekf.step({0.0, 0.0, p.theta, bearing_of(p)});
  const Pose2 e = ekf.estimate();
  EXPECT_LT(std::hypot(e.x - p.x, e.y - p.y), 1e-9);
  expect_covariance_sound(ekf.covariance());
  // Along the line of sight: variance n (floor dt)^2 = 180000 (2e-5)^2 = 7.2e-5 m^2.
  const Eigen::Vector3d eig =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(ekf.covariance()).eigenvalues();
  // The bearing pins down what the floor's noise moves (the position along the heading; the
  // compass, the heading): P stays small, and is not zero.
  EXPECT_LT(eig.maxCoeff(), 1e-5);
  EXPECT_GT(eig.maxCoeff(), 1e-8);
}

// 6c. NaN and infinite measurements are absent ones; NaN odometry holds the state.
TEST(EkfBearing, NonFiniteMeasurementsAreSkipped) {
  Pose2 truth{5.0, 20.0, 0.4};
  EkfBearingLocaliser ekf(kLandmark, truth, {});
  const Twist u{0.4, 0.2};
  for (int k = 0; k < 500; ++k) {
    LandmarkSighting s{u.v, u.w, 0.0, 0.0};
    const Pose2 before = ekf.estimate();
    truth = integrate_unicycle(truth, u, kDt);
    s.compass = truth.theta;
    s.bearing = bearing_of(truth);
    const double bad = k % 2 ? kNaN : kInf;
    switch (k % 5) {
      case 1:
        s.u = bad;
        break;
      case 2:
        s.omega = -bad;
        break;
      case 3:
        s.compass = bad;
        break;
      case 4:
        s.bearing = bad;
        break;
      default:
        break;
    }
    const EkfBearingStep r = ekf.step(s);
    const Pose2 e = ekf.estimate();
    ASSERT_TRUE(std::isfinite(e.x) && std::isfinite(e.y) && std::isfinite(e.theta)) << k;
    ASSERT_TRUE(ekf.covariance().allFinite()) << k;
    EXPECT_EQ(r.odometry, k % 5 != 1 && k % 5 != 2);
    EXPECT_EQ(r.compass, k % 5 != 3);
    EXPECT_EQ(r.bearing, k % 5 != 4);
    EXPECT_GT(std::hypot(e.x - before.x, e.y - before.y), 0.005) << k;  // it moved
  }
  expect_covariance_sound(ekf.covariance());
  // Constant input: the last odometry is the right one, and nothing is lost.
  EXPECT_LT(std::hypot(ekf.estimate().x - truth.x, ekf.estimate().y - truth.y), 1e-6);
}

// 6d. A bearing 1 rad off with the gate on is rejected: the step is the same as with no
// bearing at all, P included.
TEST(EkfBearing, GateRejectsAnOutlier) {
  EkfBearingParams params;
  params.gate = 9.0;
  Pose2 truth{5.0, 20.0, 0.4};
  EkfBearingLocaliser gated(kLandmark, truth, params), blind(kLandmark, truth, params);
  const Twist u{0.4, 0.2};
  for (int k = 0; k < 300; ++k) {
    truth = integrate_unicycle(truth, u, kDt);
    const LandmarkSighting s{u.v, u.w, truth.theta, bearing_of(truth)};
    ASSERT_TRUE(gated.step(s).bearing);  // good sightings pass the gate
    ASSERT_TRUE(blind.step(s).bearing);
  }
  truth = integrate_unicycle(truth, u, kDt);
  const EkfBearingStep r = gated.step({u.v, u.w, truth.theta, wrap_angle(bearing_of(truth) + 1)});
  const EkfBearingStep b = blind.step({u.v, u.w, truth.theta, kNaN});
  EXPECT_TRUE(r.gated);
  EXPECT_FALSE(r.bearing);
  EXPECT_FALSE(b.gated);
  EXPECT_EQ(gated.covariance(), blind.covariance());
  EXPECT_EQ(gated.estimate().x, blind.estimate().x);
  EXPECT_EQ(gated.estimate().y, blind.estimate().y);
  EXPECT_EQ(gated.estimate().theta, blind.estimate().theta);

  // Without the gate the same outlier is taken, and moves the estimate.
  params.gate = 0.0;
  EkfBearingLocaliser open(kLandmark, truth, params);
  const Pose2 p = integrate_unicycle(truth, u, kDt);
  const EkfBearingStep o = open.step({u.v, u.w, p.theta, wrap_angle(bearing_of(p) + 1)});
  EXPECT_TRUE(o.bearing);
  EXPECT_FALSE(o.gated);
}

// 7. Heading on and across +-pi: first 20 s straight along theta = pi (the compass noise puts
// every other reading on the far side of the cut), then a tight circle through it every 6.3 s.
// No jump in the error.
TEST(EkfBearing, HeadingWrapsWithoutAJump) {
  EkfBearingParams params;
  params.bearing_noise_std = 0.002;
  params.compass_noise_std = 0.002;
  params.odometry_noise_std = 0.005;
  const double angle_noise = 0.002, odometry_noise = 0.005;
  const Pose2 start{14.0, 27.0, kPi};  // passes 2 m from the landmark
  EkfBearingLocaliser ekf(kLandmark, start, params);
  std::mt19937 rng(3);
  std::normal_distribution<double> n01(0.0, 1.0);
  Pose2 truth = start;
  int crossings = 0, far_side = 0;
  double worst_heading = 0.0, worst_jump = 0.0, last_error = 0.0;
  for (int k = 0; k < 2500; ++k) {
    const Twist u = k < 1000 ? Twist{0.4, 0.0} : Twist{0.5, 1.0};
    const double before = truth.theta;
    truth = integrate_unicycle(truth, u, kDt);
    crossings += before > kPi / 2 && truth.theta < -kPi / 2;
    const Twist odo{u.v * (1 + odometry_noise * n01(rng)), u.w * (1 + odometry_noise * n01(rng))};
    const double compass = wrap_angle(truth.theta + angle_noise * n01(rng));
    far_side += k < 1000 && compass < 0.0;
    ekf.step({odo.v, odo.w, compass, wrap_angle(bearing_of(truth) + angle_noise * n01(rng))});
    const Pose2 e = ekf.estimate();
    ASSERT_GT(e.theta, -kPi);
    ASSERT_LE(e.theta, kPi);
    worst_heading = std::max(worst_heading, std::abs(wrap_angle(e.theta - truth.theta)));
    const double error = std::hypot(e.x - truth.x, e.y - truth.y);
    worst_jump = std::max(worst_jump, std::abs(error - last_error));
    last_error = error;
  }
  EXPECT_GE(crossings, 4);
  EXPECT_GT(far_side, 400);  // about half the straight stretch's 1000
  EXPECT_LT(worst_heading, 0.005);
  EXPECT_LT(worst_jump, 0.002);
  EXPECT_LT(last_error, 0.02);
}

}  // namespace
}  // namespace robocoop::behaviours
