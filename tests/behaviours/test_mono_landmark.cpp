#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "robocoop/behaviours/localisation/mono_landmark.hpp"
#include "robocoop/behaviours/models/unicycle.hpp"

namespace robocoop::behaviours {
namespace {

const Eigen::Vector2d kLandmark(10.0, 25.0);

LandmarkSighting sight(const Pose2& p, const Twist& u) {
  LandmarkSighting s;
  s.u = u.v;
  s.omega = u.w;
  s.compass = p.theta;
  s.bearing = wrap_angle(std::atan2(kLandmark.y() - p.y, kLandmark.x() - p.x) - p.theta);
  return s;
}

struct Drive {
  double worst = 0.0;  // position error after the first fix, m
  double rms = 0.0;
  int estimates = 0;
  int singular = 0;
  int became_singular = 0;
  bool any_nan = false;
};

// A robot driving with input `u` from `start` for `seconds`, localising every 20 ms; odometry
// and angles optionally noisy (relative and absolute noise).
Drive drive(Pose2 start, Twist u, double seconds, double angle_noise = 0.0,
            double odometry_noise = 0.0, const MonoLandmarkParams& params = {}) {
  MonoLandmarkLocaliser loc(kLandmark, params);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> n01(0.0, 1.0);
  Drive out;
  double sum = 0.0;
  Pose2 p = start;
  const int steps = static_cast<int>(seconds / params.period);
  for (int k = 0; k < steps; ++k) {
    LandmarkSighting s = sight(p, u);
    s.bearing += angle_noise * n01(rng);
    s.compass += angle_noise * n01(rng);
    s.u *= 1.0 + odometry_noise * n01(rng);
    s.omega *= 1.0 + odometry_noise * n01(rng);
    const MonoLandmarkStep r = loc.step(s);
    if (r.singular) ++out.singular;
    if (r.became_singular) ++out.became_singular;
    if (r.estimate) {
      if (!std::isfinite(r.estimate->x) || !std::isfinite(r.estimate->y)) out.any_nan = true;
      const double e = std::hypot(r.estimate->x - p.x, r.estimate->y - p.y);
      out.worst = std::max(out.worst, e);
      sum += e * e;
      ++out.estimates;
    }
    p = integrate_unicycle(p, u, params.period);
  }
  out.rms = out.estimates ? std::sqrt(sum / out.estimates) : std::nan("");
  return out;
}

TEST(MonoLandmark, NoInitialPoseNeededAndNoneBeforeTheWindowFills) {
  MonoLandmarkLocaliser loc(kLandmark, {});
  Pose2 p{2.0, 3.0, 0.4};
  const Twist u{0.4, 0.2};
  int first = -1;
  for (int k = 0; k < 100 && first < 0; ++k) {
    if (loc.step(sight(p, u)).estimate) first = k;
    p = integrate_unicycle(p, u, 0.02);
  }
  EXPECT_EQ(first, 15);  // the 16th sample fills a 0.3 s window of 15 intervals
  EXPECT_NEAR(loc.delay(), 0.15, 1e-12);
}

TEST(MonoLandmark, WithinAMillimetreOnANoiseFreeCircle) {
  // The seed's Theorem 1 on a circular path, every quantity exact but for the estimators' bias.
  // Without noise a short window is best: the estimators' bias is O(T^2).
  MonoLandmarkParams params;
  params.window = 0.1;
  const Drive d = drive({8.0, 18.0, 0.4}, {0.4, 0.2}, 40.0, 0.0, 0.0, params);
  EXPECT_GT(d.estimates, 1900);
  EXPECT_LT(d.worst, 1e-3);
}

TEST(MonoLandmark, StraightAtTheLandmarkIsSingularAndNeverNaN) {
  // Heading straight at the landmark: u sin(alpha) = 0, rho cannot be computed.
  const double heading = std::atan2(kLandmark.y() - 3.0, kLandmark.x() - 2.0);
  const Drive d = drive({2.0, 3.0, heading}, {0.4, 0.0}, 10.0);
  EXPECT_EQ(d.estimates, 0);  // no fix ever, and no initial pose to propagate
  EXPECT_FALSE(d.any_nan);
  EXPECT_EQ(d.became_singular, 1);
}

TEST(MonoLandmark, SingularStretchPropagatesTheLastFixWithOdometry) {
  // First a curve (fixes), then straight at the landmark (singular): the estimate is held and
  // dead-reckoned, so it stays close while the robot drives on.
  MonoLandmarkLocaliser loc(kLandmark, {});
  Pose2 p{2.0, 3.0, 0.4};
  for (int k = 0; k < 500; ++k) {
    loc.step(sight(p, {0.4, 0.2}));
    p = integrate_unicycle(p, {0.4, 0.2}, 0.02);
  }
  ASSERT_TRUE(loc.estimate().has_value());
  // Turn to face the landmark, then drive at it.
  p.theta = std::atan2(kLandmark.y() - p.y, kLandmark.x() - p.x);
  int singular = 0, became = 0;
  double worst = 0.0;
  for (int k = 0; k < 250; ++k) {
    const MonoLandmarkStep r = loc.step(sight(p, {0.4, 0.0}));
    singular += r.singular;
    became += r.became_singular;
    ASSERT_TRUE(r.estimate.has_value());
    ASSERT_TRUE(std::isfinite(r.estimate->x) && std::isfinite(r.estimate->y));
    if (k > 20) worst = std::max(worst, std::hypot(r.estimate->x - p.x, r.estimate->y - p.y));
    p = integrate_unicycle(p, {0.4, 0.0}, 0.02);
  }
  EXPECT_GT(singular, 200);
  EXPECT_EQ(became, 1);
  EXPECT_LT(worst, 0.05);
}

TEST(MonoLandmark, StoppedIsSingular) {
  const Drive d = drive({2.0, 3.0, 0.4}, {0.0, 0.0}, 5.0);
  EXPECT_EQ(d.estimates, 0);
  EXPECT_FALSE(d.any_nan);
}

TEST(MonoLandmark, NoisyMeasurementsStayWithinAFewCentimetres) {
  // The noise: bearing and compass 0.002 rad, odometry 0.5 %, on a circle 5 to 10 m
  // from the landmark. Raw fixes are off by metres (rho's relative error is
  // delta(alpha') / |alpha' + omega|, and alpha' + omega is small); weighed against the
  // odometry by their variances they are not.
  MonoLandmarkParams params;
  params.window = 1.0;
  const Drive raw = drive({5.0, 20.0, 0.4}, {0.4, 0.2}, 60.0, 0.002, 0.005, params);
  params.bearing_noise_std = 0.002;
  params.odometry_noise_std = 0.005;
  const Drive d = drive({5.0, 20.0, 0.4}, {0.4, 0.2}, 60.0, 0.002, 0.005, params);
  EXPECT_GT(d.estimates, 2500);
  EXPECT_FALSE(d.any_nan);
  EXPECT_GT(raw.rms, 0.1);
  EXPECT_LT(d.rms, 0.05);
}

TEST(MonoLandmark, AveragedFixesAreUnbiased) {
  // Circling the landmark 6 m away at 0.2 m/s, as a robot seeking its first fixes does: each
  // fix's range is off by ~8 % (1 sigma), so averaging rho = 1 / q or weighing each fix by its
  // own rho / (alpha' + omega) ends several centimetres short; fixes linearised in q about the
  // estimate and weighed by the estimate's distance average to the truth.
  MonoLandmarkParams params;
  params.window = 0.5;
  params.bearing_noise_std = 0.002;
  params.odometry_noise_std = 0.005;
  const double r = 6.0, u = 0.2;
  const Pose2 start{kLandmark.x() - r, kLandmark.y(),
                    -std::numbers::pi / 2};  // landmark on the left
  for (int seed : {1, 2, 3}) {
    MonoLandmarkLocaliser loc(kLandmark, params);
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n01(0.0, 1.0);
    Pose2 p = start;
    double radial = 0.0, sum = 0.0;
    int n = 0;
    for (int k = 0; k < 3000; ++k) {
      LandmarkSighting s = sight(p, {u, u / r});
      s.bearing += 0.002 * n01(rng);
      s.compass += 0.002 * n01(rng);
      s.u *= 1.0 + 0.005 * n01(rng);
      s.omega *= 1.0 + 0.005 * n01(rng);
      const MonoLandmarkStep step = loc.step(s);
      if (k >= 1000 && step.estimate) {  // after 20 s
        const Eigen::Vector2d e(step.estimate->x - p.x, step.estimate->y - p.y);
        // Radial: the error along the line of sight (negative: short of the truth).
        const Eigen::Vector2d away = (Eigen::Vector2d(p.x, p.y) - kLandmark).normalized();
        radial += e.dot(away);
        sum += e.squaredNorm();
        ++n;
      }
      p = integrate_unicycle(p, {u, u / r}, params.period);
    }
    ASSERT_GT(n, 1900);
    EXPECT_LT(std::abs(radial / n), 0.01) << seed;
    EXPECT_LT(std::sqrt(sum / n), 0.02) << seed;
  }
}

TEST(MonoLandmark, TheRobotsOwnTurningLeavesNoTrace) {
  // Weaving: omega ramps between -0.6 and 0.6 rad/s at 2 rad/s^2 (no low-degree polynomial
  // follows its corners), so alpha' and omega are large and opposite while the line of sight
  // turns slowly. omega filtered with the kernel matched to the alpha' estimator's cancels the
  // turning exactly in alpha' + omega; a zero-order estimator merely placed at the same delay
  // leaves fixes off by metres. Noise-free, every fix taken as it is.
  MonoLandmarkParams params;
  params.window = 0.5;
  MonoLandmarkLocaliser loc(kLandmark, params);
  Pose2 p{kLandmark.x() - 5.0, kLandmark.y() - 1.0, std::numbers::pi / 2};
  double w = 0.0, before = 0.0, rate = 2.0, worst = 0.0;
  int fixes = 0;
  for (int k = 0; k < 750; ++k) {  // 15 s, 5 to 6.5 m from the landmark
    const Twist u{0.3, w};         // over the coming step
    // The odometry's turn rate at this instant: between the steps before and after it.
    const MonoLandmarkStep step = loc.step(sight(p, {u.v, 0.5 * (before + w)}));
    if (step.estimate && !step.singular) {
      worst = std::max(worst, std::hypot(step.estimate->x - p.x, step.estimate->y - p.y));
      ++fixes;
    }
    p = integrate_unicycle(p, u, params.period);
    before = w;
    w += rate * params.period;
    if (std::abs(w) >= 0.6 - 1e-9) rate = -rate;
  }
  EXPECT_GT(fixes, 700);
  EXPECT_LT(worst, 0.08);  // a merely delayed omega: metres
}

TEST(MonoLandmark, NonFiniteMeasurementsAreSkipped) {
  MonoLandmarkLocaliser loc(kLandmark, {});
  Pose2 p{2.0, 3.0, 0.4};
  for (int k = 0; k < 100; ++k) {
    LandmarkSighting s = sight(p, {0.4, 0.2});
    if (k == 60) s.bearing = std::numeric_limits<double>::quiet_NaN();
    const MonoLandmarkStep r = loc.step(s);
    if (r.estimate) {
      ASSERT_TRUE(std::isfinite(r.estimate->x) && std::isfinite(r.estimate->y));
    }
    p = integrate_unicycle(p, {0.4, 0.2}, 0.02);
  }
  ASSERT_TRUE(loc.estimate().has_value());
  EXPECT_LT(std::hypot(loc.estimate()->x - p.x, loc.estimate()->y - p.y), 0.05);
}

}  // namespace
}  // namespace robocoop::behaviours
