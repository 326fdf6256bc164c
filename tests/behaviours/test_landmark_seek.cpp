// The manoeuvre a mono-landmark robot makes for its first fixes: landmark abeam, then a slow
// circle about it; the other way round when the way ahead is blocked; nothing without a bearing.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "robocoop/behaviours/localisation/landmark_seek.hpp"
#include "robocoop/behaviours/models/unicycle.hpp"

namespace robocoop::behaviours {
namespace {

constexpr double kPi = std::numbers::pi;

double bearing_of(const Pose2& p, const Eigen::Vector2d& landmark) {
  return wrap_angle(std::atan2(landmark.y() - p.y, landmark.x() - p.x) - p.theta);
}

TEST(LandmarkSeek, BlockedAheadLooksOnlyAhead) {
  // 8 beams from -pi, 45 degrees apart: beam 4 points straight ahead, beam 0 behind.
  std::vector<double> ranges(8, 3.0);
  const double inc = kPi / 4;
  EXPECT_FALSE(blocked_ahead(ranges, -kPi, inc, 0.6, 1.0));
  ranges[0] = 0.3;  // behind
  EXPECT_FALSE(blocked_ahead(ranges, -kPi, inc, 0.6, 1.0));
  ranges[5] = 0.5;  // 45 degrees to the left, within the sector
  EXPECT_TRUE(blocked_ahead(ranges, -kPi, inc, 0.6, 1.0));
  EXPECT_FALSE(blocked_ahead(ranges, -kPi, inc, 0.4, 1.0));  // not that close
  EXPECT_FALSE(blocked_ahead(ranges, -kPi, inc, 0.6, 0.5));  // outside a narrower sector
  ranges[5] = std::numeric_limits<double>::quiet_NaN();
  ranges[4] = 0.0;  // no return, not a return at 0
  EXPECT_FALSE(blocked_ahead(ranges, -kPi, inc, 0.6, 1.0));
}

TEST(LandmarkSeek, TurnsUntilAbeamThenCirclesTheLandmark) {
  const Eigen::Vector2d landmark(4.0, 3.0);
  const MotionLimits limits;
  LandmarkSeek seek({});
  Pose2 p{0.0, 0.0, 0.0};  // the landmark at +0.64 rad: it is kept on the left
  const Twist first = seek.command(bearing_of(p, landmark), false, limits);
  EXPECT_EQ(seek.side(), 1);
  EXPECT_EQ(first.v, 0.0);  // far from abeam: in place first
  EXPECT_LT(first.w, 0.0);  // turning right brings the landmark round to the left
  const double distance = (landmark - Eigen::Vector2d(p.x, p.y)).norm();
  double travelled = 0.0;
  for (int k = 0; k < 3000; ++k) {  // 60 s
    const Twist u = seek.command(bearing_of(p, landmark), false, limits);
    ASSERT_LE(std::abs(u.w), 0.5 * limits.w_max + 1e-12);
    ASSERT_LE(u.v, 0.2 + 1e-12);
    p = integrate_unicycle(p, u, 0.02);
    travelled += u.v * 0.02;
    if (k > 500) {
      // Abeam, within the steady lag of the turn law, and circling at about the same distance.
      EXPECT_NEAR(bearing_of(p, landmark), kPi / 2, 0.1);
      EXPECT_NEAR((landmark - Eigen::Vector2d(p.x, p.y)).norm(), distance, 0.5);
    }
  }
  EXPECT_GT(travelled, 10.0);
}

TEST(LandmarkSeek, BlockedTurnsToCircleTheOtherWay) {
  const MotionLimits limits;
  LandmarkSeek seek({});
  const double abeam_left = kPi / 2;
  EXPECT_GT(seek.command(abeam_left, false, limits).v, 0.0);  // aligned: drives
  const Twist blocked = seek.command(abeam_left, true, limits);
  EXPECT_EQ(seek.side(), -1);
  EXPECT_EQ(blocked.v, 0.0);
  EXPECT_NE(blocked.w, 0.0);
  // Still blocked while turning round: no flip back.
  seek.command(abeam_left, true, limits);
  EXPECT_EQ(seek.side(), -1);
  EXPECT_GT(seek.command(-abeam_left, false, limits).v, 0.0);  // the other side abeam: drives
}

TEST(LandmarkSeek, ACarDrivesFromTheStart) {
  // It cannot turn in place: it steers toward abeam while driving.
  LandmarkSeekParams params;
  params.turns_in_place = false;
  LandmarkSeek seek(params);
  const Twist u = seek.command(0.3, false, {});
  EXPECT_GT(u.v, 0.0);
  EXPECT_LT(u.w, 0.0);
  // Blocked: it backs away straight for a while (it cannot turn round in place), then drives
  // round the other way.
  const Twist back = seek.command(0.3, true, {});
  EXPECT_LT(back.v, 0.0);
  EXPECT_EQ(back.w, 0.0);
  EXPECT_EQ(seek.side(), -1);
  int reversing = 1;
  while (seek.command(0.3, false, {}).v < 0.0) ++reversing;
  EXPECT_EQ(reversing, 100);
  EXPECT_GT(seek.command(0.3, false, {}).v, 0.0);
}

TEST(LandmarkSeek, NoBearingNoMotion) {
  LandmarkSeek seek({});
  const Twist u = seek.command(std::numeric_limits<double>::quiet_NaN(), false, {});
  EXPECT_EQ(u.v, 0.0);
  EXPECT_EQ(u.w, 0.0);
}

}  // namespace
}  // namespace robocoop::behaviours
