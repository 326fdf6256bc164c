// Localisation in whole runs: `localisation: odometry` (dead reckoning from the true start, the
// baseline) drives the robots on their own estimates; its error grows with the odometry's noise
// and with what the wheels do not see; `localisation_rmse_m` is there only for estimates.
// `mono-landmark` (the seed's Theorem 1) finds the pose with no initial one, seeking fixes
// first, and meets the issue's target on the shipped landmark scenario; `ekf-bearing` is the
// baseline with the same sensors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "run_test_support.hpp"

namespace robocoop::experiments {
namespace {

using run_support::Outcome;

Outcome swap_on_odometry(double noise) {
  return run_support::run_shipped(
      "swap-8.yaml", {"families.Robot.localisation.method=odometry",
                      "families.Robot.sensors.odometry.noise_std=" + std::to_string(noise)});
}

TEST(LocalisationRuns, OdometryDrivesTheSwapOnItsOwnEstimate) {
  const Outcome exact = swap_on_odometry(0.0);
  EXPECT_EQ(exact.metric("goals_reached"), 8.0);
  EXPECT_EQ(exact.metric("collisions_robot"), 0.0);
  // Without noise only the integration differs from the body's (per control period, from two
  // wheel readings, against per physics step): millimetres.
  EXPECT_LT(exact.metric("localisation_rmse_m"), 0.01);
  // The recorded estimate is the robot's own, not the truth.
  double largest = 0.0;
  for (const PoseRow& p : exact.rows.poses_) {
    ASSERT_TRUE(p.x_est && p.y_est);
    largest = std::max(largest, std::hypot(p.x - *p.x_est, p.y - *p.y_est));
  }
  EXPECT_GT(largest, 0.0);
  const Outcome noisy = swap_on_odometry(0.02);
  EXPECT_GT(noisy.metric("localisation_rmse_m"), 2.0 * exact.metric("localisation_rmse_m"));
}

TEST(LocalisationRuns, OdometryDoesNotSeeADisturbance) {
  // A turn-rate bias on the body, invisible to the wheels: the dead-reckoned heading drifts by
  // 0.15 rad/s x 4 s and the estimate with it.
  const Outcome o = run_support::run_recorded(load_scenario_text(R"(robocoop: 1
name: pushed
duration: 60
world: { bounds: { min: [-5, -10], max: [25, 10] } }
families:
  Robot:
    sensors: { odometry: { noise_std: 0.0 } }
    localisation: { method: odometry }
agents: [ { id: R, family: Robot, pose: [0, 0, 0], goal: [20, 0] } ]
disturbances: [ { agent: R, from: 5, to: 9, w_bias: 0.15 } ]
)",
                                                                 "pushed.yaml"));
  EXPECT_GT(o.metric("localisation_rmse_m"), 0.3);
}

std::vector<const EventRow*> events_of(const Outcome& o, const std::string& kind,
                                       std::uint32_t agent) {
  std::vector<const EventRow*> out;
  for (const EventRow& e : o.rows.events_)
    if (e.kind == kind && e.agent == agent) out.push_back(&e);
  return out;
}

TEST(LocalisationRuns, MonoLandmarkFindsItsPoseAndDrivesOnIt) {
  // The issue's target: bearing and compass noise 0.002 rad, odometry 0.5 %, each robot on its
  // own mono-landmark estimate reaches its goal with localisation_rmse_m <= 0.1 m.
  const Outcome o = run_support::run_shipped("landmark.yaml");
  EXPECT_EQ(o.metric("goals_reached"), 2.0);
  EXPECT_EQ(o.metric("collisions_robot"), 0.0);
  EXPECT_EQ(o.metric("collisions_obstacle"), 0.0);
  EXPECT_LE(o.metric("localisation_rmse_m"), 0.1);
  for (std::uint32_t agent : {0u, 1u}) {
    // No initial pose: no estimate at the start, one from the first fix on, always finite.
    bool before = false, after = false, moved_unsettled = false;
    const auto settled = events_of(o, "localisation_settled", agent);
    ASSERT_EQ(settled.size(), 1u) << agent;
    double worst_after_settling = 0.0;
    for (const PoseRow& p : o.rows.poses_) {
      if (p.agent != agent) continue;
      if (!p.x_est) {
        EXPECT_FALSE(after) << "an estimate, once there, stays";
        before = true;
        continue;
      }
      // Seeking fixes until the estimate settles, it moves (Theorem 1 needs u sin(alpha) != 0).
      if (p.t < settled[0]->t && std::abs(p.v) > 0.1) moved_unsettled = true;
      after = true;
      ASSERT_TRUE(std::isfinite(*p.x_est) && std::isfinite(*p.y_est) &&
                  std::isfinite(*p.theta_est));
      if (p.t > settled[0]->t)
        worst_after_settling =
            std::max(worst_after_settling, std::hypot(p.x - *p.x_est, p.y - *p.y_est));
    }
    EXPECT_TRUE(before && after && moved_unsettled) << agent;
    EXPECT_LT(worst_after_settling, 0.15) << agent;
    // Turning in place at the hand-over is singular (u = 0): recorded, not a NaN.
    EXPECT_FALSE(events_of(o, "localisation_singular", agent).empty()) << agent;
  }
}

TEST(LocalisationRuns, EkfBearingOnTheSameScenario) {
  // The baseline, from the true start, with the same sensors and the same noise.
  const Outcome ekf =
      run_support::run_shipped("landmark.yaml", {"families.Robot.localisation.method=ekf-bearing"});
  EXPECT_EQ(ekf.metric("goals_reached"), 2.0);
  EXPECT_LT(ekf.metric("localisation_rmse_m"), 0.02);
  for (const PoseRow& p : ekf.rows.poses_) ASSERT_TRUE(p.x_est.has_value());  // from the start
}

TEST(LocalisationRuns, ACarFindsItsPoseWithoutTurningInPlace) {
  const Outcome o = run_support::run_recorded(load_scenario_text(R"(robocoop: 1
name: car-landmark
duration: 60
world: { landmarks: [ { id: L1, position: [5, 3] } ] }
families:
  Car:
    model: car-like
    wheelbase: 0.3
    limits: { steer_max: 0.6 }
    sensors: { bearing: { noise_std: 0.002 }, compass: { noise_std: 0.002 }, odometry: { noise_std: 0.005 } }
    localisation: { method: mono-landmark, window: 0.5 }
agents: [ { id: C1, family: Car, pose: [0, 0, 0], goal: [10, 0] } ]
)",
                                                                 "car-landmark.yaml"));
  EXPECT_EQ(o.metric("goals_reached"), 1.0);
  EXPECT_LT(o.metric("localisation_rmse_m"), 0.1);
  EXPECT_EQ(events_of(o, "localisation_settled", 0).size(), 1u);
}

TEST(LocalisationRuns, GroundTruthHasNoLocalisationMetric) {
  const Outcome o = run_support::run_shipped("swap-8.yaml", {"duration=5"});
  EXPECT_FALSE(o.result.metric("localisation_rmse_m").has_value());
}

}  // namespace
}  // namespace robocoop::experiments
