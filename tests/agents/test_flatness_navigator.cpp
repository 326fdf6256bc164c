// The robot's side of the flatness planner (FlatnessNavigator): the two steps per period, the
// final approach at rest on the goal, turning in place, and the safe fallback when no section
// can be planned. The robot here tracks its reference perfectly (its estimate is the
// reference), so what is tested is the planning alone.
#include "robocoop/agents/flatness_navigator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace robocoop::agents {
namespace {

using behaviours::Obstacle;
using behaviours::Pose2;
using behaviours::Reference;

RobotConfig config() {
  RobotConfig c;
  c.planner = PlannerMethod::flatness;
  return c;
}

struct Drive {
  Drive() = default;
  explicit Drive(const RobotConfig& c) : nav(c, RobotTiming{}) {}

  FlatnessNavigator nav{config(), RobotTiming{}};
  std::vector<FlatnessNavigator::Notice> notices;
  PlannerStats stats;
  Pose2 pose;
  double now = 0.0;
  std::vector<Reference> refs;
  std::vector<NeighbourSection> neighbours;  // what the robot has received from the others
  bool held = false;  // the robot stays where it is (held back: the safety layer, a push)

  // Steps the navigator every control period for `seconds`, the robot on its reference.
  void run(double seconds, const Eigen::Vector2d& goal, std::span<const Obstacle> obstacles = {},
           std::optional<double> heading = std::nullopt) {
    const double dt = RobotTiming{}.control_dt;
    for (const double end = now + seconds; now < end - 1e-9; now += dt) {
      FlatnessNavigator::Inputs in;
      in.now = now;
      in.estimate = pose;
      in.objective = goal;
      in.goal_heading = heading;
      in.obstacles = obstacles;
      in.neighbours = neighbours;
      const Reference r = nav.step(in, notices, stats);
      refs.push_back(r);
      if (!held) pose = r.pose;
    }
  }
};

bool finite(const Reference& r) {
  return std::isfinite(r.pose.x) && std::isfinite(r.pose.y) && std::isfinite(r.pose.theta) &&
         std::isfinite(r.twist.v) && std::isfinite(r.twist.w);
}

TEST(FlatnessNavigator, DrivesToTheGoalAndStopsOnItWithinTheLimits) {
  Drive d;
  d.run(30.0, {6.0, 2.0});
  EXPECT_TRUE(d.notices.empty()) << d.notices.front().detail;
  EXPECT_GT(d.stats.solves, 20u);
  EXPECT_EQ(d.stats.failures, 0u);
  EXPECT_NEAR(d.pose.x, 6.0, 0.05);
  EXPECT_NEAR(d.pose.y, 2.0, 0.05);
  EXPECT_NEAR(d.refs.back().twist.v, 0.0, 1e-6);
  const behaviours::MotionLimits lim;
  for (std::size_t k = 0; k < d.refs.size(); ++k) {
    ASSERT_TRUE(finite(d.refs[k])) << k;
    EXPECT_LE(d.refs[k].twist.v, lim.v_max * (1 + 1e-3)) << k;
    EXPECT_GE(d.refs[k].twist.v, -1e-9) << k;
    EXPECT_LE(std::abs(d.refs[k].twist.w), lim.w_max * (1 + 1e-3)) << k;
  }
  // The time cost drives at (nearly) full speed on the way.
  double fastest = 0.0;
  for (const Reference& r : d.refs) fastest = std::max(fastest, r.twist.v);
  EXPECT_GT(fastest, 0.9 * lim.v_max);
}

// How many notices of a kind and detail there are.
std::size_t count_notices(const std::vector<FlatnessNavigator::Notice>& notices, const std::string& detail) {
  return static_cast<std::size_t>(std::count_if(notices.begin(), notices.end(), [&](const FlatnessNavigator::Notice& n) {
    return n.kind == "planner_fallback" && n.detail == detail;
  }));
}

TEST(FlatnessNavigator, AHeldBackRobotIsPlannedFromWhereItIsNotFromAReferenceRunningAhead) {
  // Under way at full speed, the robot is held where it is for 4 s. Each section starts on the
  // robot (offset by the drift) but keeps the reference's speed by continuity, so the reference
  // ran ahead by v T_c = 0.25 m again every period at full speed, under the 0.5 m beyond which
  // it is planned again from the robot at rest: a robot the safety layer held stood so for good,
  // its reference never on it. Now, held two periods running (behind, having gone less than a
  // quarter of the reference's way), it is planned from where it is, at rest, and sets off
  // again from there; released, it goes on to its goal.
  Drive d;
  d.run(4.0, {10.0, 0.0});
  ASSERT_GT(d.refs.back().twist.v, 0.45);
  d.held = true;
  d.run(4.0, {10.0, 0.0});
  const Eigen::Vector2d at(d.pose.x, d.pose.y);
  double nearest = 1e9, slowest = 1e9, farthest = 0.0;  // over the last 2 s held
  for (std::size_t k = d.refs.size() - 100; k < d.refs.size(); ++k) {
    const double apart = (Eigen::Vector2d(d.refs[k].pose.x, d.refs[k].pose.y) - at).norm();
    nearest = std::min(nearest, apart);
    farthest = std::max(farthest, apart);
    slowest = std::min(slowest, d.refs[k].twist.v);
  }
  EXPECT_LT(nearest, 0.02);
  EXPECT_LT(slowest, 0.05);
  EXPECT_LT(farthest, 0.3);
  d.held = false;
  d.run(30.0, {10.0, 0.0});
  EXPECT_NEAR(d.pose.x, 10.0, 0.05);
  EXPECT_NEAR(d.pose.y, 0.0, 0.05);
}

TEST(FlatnessNavigator, BrakesAtOnceWhenANeighbourAnnouncesBrakingInItsWay) {
  // Under way at speed, after this period's planned step, it learns that a neighbour stands
  // braking 0.9 m ahead, on the sections it executes: it brakes at that very control step (not
  // at its next planned step), says so, and announces the braking as its own intention.
  Drive d;
  d.run(4.3, {10.0, 0.0});  // the planned step ran at 4.24 s
  ASSERT_GT(d.refs.back().twist.v, 0.4);
  const Eigen::Vector2d ahead(d.pose.x + 0.9, d.pose.y);
  NeighbourSection n;
  n.id = 7;
  n.section = behaviours::braking_section({{ahead.x(), ahead.y(), M_PI}, {0.0, 0.0}}, d.now, 0.5, 10.0);
  d.neighbours = {n};
  const std::size_t before = d.refs.size();
  d.run(0.04, {10.0, 0.0});
  EXPECT_EQ(count_notices(d.notices, "a neighbour brakes in the way"), 1u);
  EXPECT_EQ(d.nav.intuitive().kind, behaviours::Section::Kind::braking);
  const double v0 = d.refs[before].twist.v;
  d.run(1.5, {10.0, 0.0});
  // It executes the braking to the end of the next period (5.0 s): the speed falls at a_max all
  // that time; then it plans again, round the neighbour, and never comes within the two radii.
  const behaviours::MotionLimits lim;
  const double dt = RobotTiming{}.control_dt;
  const std::size_t until = before + static_cast<std::size_t>(std::lround((5.0 - 4.3) / dt));
  for (std::size_t k = before + 1; k <= until; ++k) {
    EXPECT_NEAR(d.refs[k].twist.v, d.refs[k - 1].twist.v - lim.a_max * dt, 1e-6) << k;
  }
  EXPECT_NEAR(d.refs[until].twist.v, v0 - lim.a_max * (5.0 - 4.3), 0.02);
  for (std::size_t k = before; k < d.refs.size(); ++k)
    EXPECT_GT((Eigen::Vector2d(d.refs[k].pose.x, d.refs[k].pose.y) - ahead).norm(), 0.4) << k;
}

TEST(FlatnessNavigator, ABrakingNeighbourOffItsWayChangesNothing) {
  // The same neighbour, braking 2 m to the side: no reason to stop.
  Drive d;
  d.run(4.3, {10.0, 0.0});
  NeighbourSection n;
  n.section = behaviours::braking_section({{d.pose.x + 0.9, d.pose.y + 2.0, M_PI}, {0.0, 0.0}}, d.now, 0.5, 10.0);
  d.neighbours = {n};
  d.run(1.0, {10.0, 0.0});
  EXPECT_EQ(count_notices(d.notices, "a neighbour brakes in the way"), 0u);
  EXPECT_GT(d.refs.back().twist.v, 0.4);
}

TEST(FlatnessNavigator, ArrivesFacingTheGoalHeadingWhenGiven) {
  // The goal is up and to the right; arriving facing +y needs a bend the straight way has not.
  Drive d;
  d.run(30.0, {5.0, 2.0}, {}, M_PI / 2);
  EXPECT_EQ(d.stats.failures, 0u);
  EXPECT_NEAR(d.pose.x, 5.0, 0.05);
  EXPECT_NEAR(d.pose.y, 2.0, 0.05);
  EXPECT_NEAR(behaviours::wrap_angle(d.pose.theta - M_PI / 2), 0.0, 0.1);
  // Without the heading it arrives along the straight way (about atan2(2, 5)).
  Drive free;
  free.run(30.0, {5.0, 2.0});
  EXPECT_GT(std::abs(behaviours::wrap_angle(free.pose.theta - M_PI / 2)), 0.5);
}

TEST(FlatnessNavigator, TurnsInPlaceFirstWhenTheGoalIsBehind) {
  Drive d;
  d.run(25.0, {-4.0, 0.0});
  // It does not move off until it faces the way within turn_in_place (1 rad) of it: on the
  // spot, the flat output cannot turn.
  const auto off = std::find_if(d.refs.begin(), d.refs.end(), [](const Reference& r) { return r.twist.v > 1e-3; });
  ASSERT_NE(off, d.refs.end());
  EXPECT_LT(std::abs(behaviours::wrap_angle(off->pose.theta - M_PI)), 1.0);
  EXPECT_GT(std::abs(off->pose.theta), 1.0);  // it did turn
  for (auto r = d.refs.begin(); r != off; ++r) ASSERT_LT(std::hypot(r->pose.x, r->pose.y), 1e-6);
  EXPECT_NEAR(d.pose.x, -4.0, 0.05);
  EXPECT_NEAR(d.pose.y, 0.0, 0.05);
}

TEST(FlatnessNavigator, GoesAroundAnObstacleOnTheGoalLine) {
  const std::vector<Obstacle> obstacles{behaviours::Circle{{3.0, 0.0}, 0.8}};
  Drive d;
  d.run(40.0, {6.0, 0.0}, obstacles);
  EXPECT_EQ(d.stats.failures, 0u);
  EXPECT_NEAR(d.pose.x, 6.0, 0.05);
  for (const Reference& r : d.refs) {
    ASSERT_GE(std::hypot(r.pose.x - 3.0, r.pose.y) - 0.8, 0.2 + 0.1 - 0.01) << r.pose.x << ", " << r.pose.y;
  }
}

TEST(FlatnessNavigator, AnObstacleTooCloseToAvoidFallsBackToBraking) {
  Drive d;
  d.run(6.0, {20.0, 0.0});
  ASSERT_GT(d.refs.back().twist.v, 0.45);  // cruising along +x
  ASSERT_TRUE(d.notices.empty());
  // A wall appears (a late detection) just ahead: at 0.5 m/s the robot needs 0.25 m to stop and
  // turns on a radius of 0.33 m at best, so no section keeps the clearance.
  const double x = d.pose.x + 0.45;
  const std::vector<Obstacle> wall{behaviours::Polygon{{{x, -5.0}, {x + 1.0, -5.0}, {x + 1.0, 5.0}, {x, 5.0}}}};
  const std::size_t before = d.refs.size();
  d.run(4.0, {20.0, 0.0}, wall);
  ASSERT_FALSE(d.notices.empty());
  EXPECT_EQ(d.notices.front().kind, "planner_fallback");
  EXPECT_GT(d.stats.failures, 0u);
  // Braking: the speed never rises again, and the robot is at rest within the 4 s.
  for (std::size_t k = before; k < d.refs.size(); ++k) {
    ASSERT_TRUE(finite(d.refs[k])) << k;
    if (k > before) {
      EXPECT_LE(d.refs[k].twist.v, d.refs[k - 1].twist.v + 1e-9) << k;
    }
  }
  EXPECT_NEAR(d.refs.back().twist.v, 0.0, 1e-9);
}

TEST(FlatnessNavigator, StartingInsideTheClearanceFacingAnObstacleItTurnsAwayAndArrives) {
  // The obstacle's edge is 0.25 m ahead: inside the clearance (radius 0.2 + margin 0.1).
  const std::vector<Obstacle> obstacles{behaviours::Circle{{0.45, 0.0}, 0.2}};
  Drive d;
  d.run(30.0, {3.0, 0.0}, obstacles);
  EXPECT_EQ(d.stats.failures, 0u);
  EXPECT_NEAR(d.pose.x, 3.0, 0.05);
  EXPECT_NEAR(d.pose.y, 0.0, 0.05);
  // It never comes closer than it started.
  for (const Reference& r : d.refs) {
    ASSERT_GE(std::hypot(r.pose.x - 0.45, r.pose.y) - 0.2, 0.25 - 0.011);
  }
}

TEST(FlatnessNavigator, AtRestFacingANeighbourTooCloseItTurnsAwayAndGoesRound) {
  // A parked neighbour 0.45 m ahead, centre to centre: inside the separation (the two radii and
  // the margin, 0.5 m), on the way to the goal behind it. From rest a section sets off forward,
  // toward it: no section can keep the separation it has (before 0.9.0 it stood there braking
  // for good); so it turns across first, to the right, then goes round, and arrives.
  Drive d;
  const Eigen::Vector2d parked(0.45, 0.0);
  NeighbourSection n;
  n.id = 3;
  n.section =
      behaviours::braking_section({{parked.x(), parked.y(), M_PI}, {0.0, 0.0}}, 0.0, 0.5, 100.0);
  d.neighbours = {n};
  d.run(30.0, {3.0, 0.0});
  EXPECT_NEAR(d.pose.x, 3.0, 0.05);
  EXPECT_NEAR(d.pose.y, 0.0, 0.05);
  EXPECT_LE(d.stats.failures, 2u);
  // It set off turned to the right, across the line to the neighbour.
  const auto moving = std::find_if(d.refs.begin(), d.refs.end(),
                                   [](const Reference& r) { return r.twist.v > 0.01; });
  ASSERT_NE(moving, d.refs.end());
  EXPECT_LT(moving->pose.theta, -1.0);
  // It never comes closer than it started (less the planner's start slack).
  for (const Reference& r : d.refs)
    ASSERT_GE((Eigen::Vector2d(r.pose.x, r.pose.y) - parked).norm(), 0.45 - 0.011);
}

// --- a car-like robot -----------------------------------------------------------------------

RobotConfig car_config() {
  RobotConfig c = config();
  c.car_like = behaviours::CarLikeGeometry{0.3, 0.6};  // turning radius 0.44 m at the tightest
  return c;
}

// Every reference within the car's curvature bound: |w| <= kappa_max v (v >= 0), so that
// where a unicycle would turn on the spot, a car does not turn at all.
void expect_drivable_by_a_car(const Drive& d, double kappa) {
  for (std::size_t k = 0; k < d.refs.size(); ++k) {
    const Reference& r = d.refs[k];
    ASSERT_TRUE(finite(r)) << k;
    ASSERT_GE(r.twist.v, -1e-9) << k;
    ASSERT_LE(std::abs(r.twist.w), 1.03 * kappa * r.twist.v + 1e-6)
        << k << ": v " << r.twist.v << " w " << r.twist.w;
  }
}

TEST(FlatnessNavigator, CarLikeNeverTurnsInPlaceWhenTheGoalIsBehind) {
  // A unicycle turns on the spot first (TurnsInPlaceFirstWhenTheGoalIsBehind); a car drives a
  // forward arc round to it.
  const RobotConfig c = car_config();
  Drive d(c);
  d.run(40.0, {-3.0, 0.0});
  expect_drivable_by_a_car(d, c.car_like->max_curvature());
  EXPECT_NEAR(d.pose.x, -3.0, 0.05);
  EXPECT_NEAR(d.pose.y, 0.0, 0.05);
}

TEST(FlatnessNavigator, CarLikeGoesAroundAnObstacleOnTheGoalLine) {
  const std::vector<Obstacle> obstacles{behaviours::Circle{{3.0, 0.0}, 0.8}};
  const RobotConfig c = car_config();
  Drive d(c);
  d.run(40.0, {6.0, 0.0}, obstacles);
  EXPECT_EQ(d.stats.failures, 0u);
  expect_drivable_by_a_car(d, c.car_like->max_curvature());
  EXPECT_NEAR(d.pose.x, 6.0, 0.05);
  EXPECT_NEAR(d.pose.y, 0.0, 0.05);
  for (const Reference& r : d.refs)
    ASSERT_GE(std::hypot(r.pose.x - 3.0, r.pose.y) - 0.8, 0.2 + 0.1 - 0.01)
        << r.pose.x << ", " << r.pose.y;
}

TEST(FlatnessNavigator, CarLikeFacingAnObstacleAtRestNeverTurnsOnTheSpot) {
  // Inside the clearance and facing the obstacle a unicycle turns away on the spot
  // (StartingInsideTheClearance...); a car cannot: it goes forward only where that does not
  // bring it closer, and otherwise stays, each failed plan recorded as a fallback.
  const std::vector<Obstacle> obstacles{behaviours::Circle{{0.45, 0.0}, 0.2}};
  const RobotConfig c = car_config();
  Drive d(c);
  d.run(5.0, {3.0, 0.0}, obstacles);
  expect_drivable_by_a_car(d, c.car_like->max_curvature());
  for (const Reference& r : d.refs)
    ASSERT_GE(std::hypot(r.pose.x - 0.45, r.pose.y) - 0.2, 0.25 - 0.011);
  for (const FlatnessNavigator::Notice& n : d.notices) EXPECT_EQ(n.kind, "planner_fallback");
}

}  // namespace
}  // namespace robocoop::agents
