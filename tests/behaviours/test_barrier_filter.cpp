// The safety filter alone (docs/safety.md): robots driven by commands that would collide, the
// filter between, integrated exactly; what it must guarantee, and what it must leave alone.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "robocoop/behaviours/models/unicycle.hpp"
#include "robocoop/behaviours/safety/barrier_filter.hpp"

namespace robocoop::behaviours {
namespace {

using Eigen::Vector2d;

constexpr double kDt = 0.02;

struct Body {
  Pose2 pose;
  Twist command;  // the last one, what the body does
  double radius = 0.2;
  MotionLimits limits;
  std::optional<double> max_curvature;
  // What it wants, whatever is in the way: drive at `speed` toward `aim`, or brake.
  std::optional<Vector2d> aim;
  double speed = 0.0;
  bool filtered = true;
  std::optional<Twist> wants;  // a fixed command instead of the aim
};

Twist nominal(const Body& b) {
  if (b.wants) return *b.wants;
  if (!b.aim) return {};
  const double heading = std::atan2(b.aim->y() - b.pose.y, b.aim->x() - b.pose.x);
  return {b.speed,
          std::clamp(3.0 * wrap_angle(heading - b.pose.theta), -b.limits.w_max, b.limits.w_max)};
}

struct World {
  std::vector<Body> bodies;
  std::vector<Obstacle> obstacles;
  std::optional<std::pair<Vector2d, Vector2d>> bounds;
  BarrierParams params;
  double min_gap = std::numeric_limits<double>::infinity();        // centre distance - radii
  double min_clearance = std::numeric_limits<double>::infinity();  // to obstacles and walls
  int stops = 0;
  bool finite = true;

  // Reports `delay` periods old, brought forward with their own twist (as the Safety block
  // does), with what that may miss.
  int delay = 0;
  std::vector<std::vector<Body>> history;

  SafetyResult filter(std::size_t i) const {
    const Body& b = bodies[i];
    const std::vector<Body>& heard =
        history.size() > static_cast<std::size_t>(delay) ? history[history.size() - 1 - delay]
                                                          : bodies;
    const double age = history.size() > static_cast<std::size_t>(delay) ? delay * kDt : 0.0;
    std::vector<SafetyNeighbour> near;
    for (std::size_t j = 0; j < bodies.size(); ++j) {
      if (j == i) continue;
      const Body& o = heard[j];
      const Pose2 q = integrate_unicycle(o.pose, o.command, age);
      SafetyNeighbour n;
      n.id = static_cast<int>(j);
      n.position = {q.x, q.y};
      n.heading = q.theta;
      n.velocity = o.command.v * Vector2d(std::cos(q.theta), std::sin(q.theta));
      n.turn_rate = o.command.w;
      n.radius = o.radius;
      n.reciprocal = o.filtered;
      n.uncertainty = 0.5 * o.limits.a_max * age * age;
      n.speed_uncertainty = o.limits.a_max * age;
      near.push_back(n);
    }
    SafetyProblem p;
    p.pose = b.pose;
    p.radius = b.radius;
    p.limits = b.limits;
    p.max_curvature = b.max_curvature;
    p.nominal = nominal(b);
    p.previous = b.command;
    p.control_dt = kDt;
    p.neighbours = near;
    p.obstacles = obstacles;
    p.bounds = bounds;
    return barrier_filter(p, params);
  }

  void step() {
    history.push_back(bodies);
    std::vector<Twist> next;
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const Body& b = bodies[i];
      if (!b.filtered) {
        next.push_back(limit_twist(nominal(b), b.command, b.limits, kDt));
        continue;
      }
      const SafetyResult r = filter(i);
      stops += r.stopped ? 1 : 0;
      finite = finite && std::isfinite(r.command.v) && std::isfinite(r.command.w);
      // The command is within one period's reach of the last one and within the limits.
      EXPECT_LE(std::abs(r.command.v - b.command.v), b.limits.a_max * kDt + 1e-9);
      EXPECT_LE(std::abs(r.command.w - b.command.w), b.limits.dw_max * kDt + 1e-9);
      EXPECT_LE(std::abs(r.command.v), b.limits.v_max + 1e-9);
      next.push_back(r.command);
    }
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      bodies[i].command = next[i];
      bodies[i].pose = integrate_unicycle(bodies[i].pose, next[i], kDt);
    }
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      const Vector2d c(bodies[i].pose.x, bodies[i].pose.y);
      for (std::size_t j = i + 1; j < bodies.size(); ++j)
        min_gap = std::min(min_gap, (c - Vector2d(bodies[j].pose.x, bodies[j].pose.y)).norm() -
                                        bodies[i].radius - bodies[j].radius);
      for (const Obstacle& o : obstacles)
        min_clearance = std::min(min_clearance, signed_distance(c, o) - bodies[i].radius);
      if (bounds) {
        const auto& [lo, hi] = *bounds;
        min_clearance = std::min(
            {min_clearance, c.x() - lo.x() - bodies[i].radius, hi.x() - c.x() - bodies[i].radius,
             c.y() - lo.y() - bodies[i].radius, hi.y() - c.y() - bodies[i].radius});
      }
    }
  }
  void run(double seconds) {
    for (int k = 0; k < static_cast<int>(seconds / kDt); ++k) step();
  }
};

Body moving(double x, double y, double theta, const Vector2d& aim, const MotionLimits& lim,
            double radius = 0.2) {
  Body b;
  b.pose = {x, y, theta};
  b.limits = lim;
  b.radius = radius;
  b.aim = aim;
  b.speed = lim.v_max;
  b.command = {lim.v_max, 0.0};  // already at full speed
  return b;
}

TEST(BarrierFilter, NothingNearLeavesTheCommandAsItIs) {
  SafetyProblem p;
  p.pose = {0, 0, 0};
  p.nominal = {0.4, 0.3};
  p.previous = {0.4, 0.3};
  const SafetyResult r = barrier_filter(p, {});
  EXPECT_FALSE(r.changed);
  EXPECT_FALSE(r.stopped);
  EXPECT_EQ(r.command.v, 0.4);
  EXPECT_EQ(r.command.w, 0.3);
  EXPECT_EQ(r.rows, 0);
}

// Two robots at full speed straight at each other, for several speed and braking limits: they
// stop short of each other, however late the limits let them brake.
TEST(BarrierFilter, AHeadOnPairNeverComesCloserThanTheSafeDistance) {
  for (double v : {0.3, 0.5, 1.0})
    for (double a : {0.3, 0.5, 1.5}) {
      const MotionLimits lim{v, 1.5, a, 3.0};
      World w;
      w.bodies = {moving(-4, 0, 0, {4, 0}, lim), moving(4, 0, std::numbers::pi, {-4, 0}, lim)};
      w.run(20.0);
      EXPECT_GT(w.min_gap, 0.0) << "v_max " << v << " a_max " << a;
      // And they stopped: nothing was gained by pressing on.
      EXPECT_LT(std::abs(w.bodies[0].command.v), 0.05) << "v_max " << v << " a_max " << a;
      EXPECT_TRUE(w.finite);
    }
}

// A leader braking as hard as it can in front of a follower at full speed: the follower,
// whose nominal command keeps its speed, stops behind it.
TEST(BarrierFilter, AFollowerStopsBehindALeaderThatBrakesHard) {
  const MotionLimits lim{0.8, 1.5, 0.5, 3.0};
  World w;
  w.bodies = {moving(0, 0, 0, {40, 0}, lim), moving(1.0, 0, 0, {40, 0}, lim)};
  w.run(2.0);  // in convoy: nothing to do
  EXPECT_GT(w.min_gap, 0.5);
  w.bodies[1].aim.reset();  // the leader brakes (its filter leaves braking alone)
  w.run(10.0);
  EXPECT_GT(w.min_gap, 0.0);
}

// The same with reports up to 0.6 s late: the follower hears a leader that is still
// fast while it is braking, and must count on its having slowed.
TEST(BarrierFilter, AFollowerStopsBehindALeaderItHearsLate) {
  for (double a : {0.3, 0.5, 1.0})
    for (int delay : {5, 12, 20, 30})
      for (double gap : {0.5, 0.8, 1.5}) {
        const MotionLimits lim{0.6, 1.5, a, 3.0};
        World w;
        w.delay = delay;
        w.bodies = {moving(0, 0, 0, {40, 0}, lim), moving(gap, 0, 0, {40, 0}, lim)};
        w.run(2.0);
        w.bodies[1].aim.reset();
        w.run(10.0);
        EXPECT_GT(w.min_gap, 0.0) << "a_max " << a << " delay " << delay << " gap " << gap;
      }
}

TEST(BarrierFilter, ARobotAimedAtAWallStopsShortOfIt) {
  for (double v : {0.3, 1.0}) {
    const MotionLimits lim{v, 2.0, 0.5, 3.0};
    World w;
    w.bounds = std::make_pair(Vector2d(-10, -10), Vector2d(5, 10));
    w.bodies = {moving(0, 0, 0, {20, 0}, lim)};
    w.run(15.0);
    EXPECT_GT(w.min_clearance, 0.0) << "v_max " << v;
    EXPECT_LT(w.bodies[0].pose.x, 5.0 - 0.2);
  }
}

TEST(BarrierFilter, ARobotAimedAtAPolygonCornerStopsShortOfIt) {
  const MotionLimits lim{0.8, 1.5, 0.5, 3.0};
  World w;
  // A square turned 45 degrees, its corner toward the robot.
  w.obstacles = {Polygon{{{4, 0}, {5, 1}, {6, 0}, {5, -1}}}};
  w.bodies = {moving(0, 0, 0, {10, 0}, lim, 0.3)};
  w.run(15.0);
  EXPECT_GT(w.min_clearance, 0.0);
  // And a circle.
  World c;
  c.obstacles = {Circle{{4, 0.2}, 0.5}};
  c.bodies = {moving(0, 0, 0, {10, 0}, lim, 0.3)};
  c.run(15.0);
  EXPECT_GT(c.min_clearance, 0.0);
}

// A robot backing and turning toward an obstacle behind it, as a tracker chasing a reference
// behind does (a generated crossing, where it hit the obstacle in 0.10.0's first filter, which
// saw neither that turning swings the way it backs toward the obstacle nor how much of a turn
// moves the look-ahead point): it stops short.
TEST(BarrierFilter, ARobotBackingAndTurningTowardAnObstacleStopsShort) {
  const MotionLimits lim{0.55, 0.9, 0.5, 3.0};
  for (const double turn : {-0.9, 0.0, 0.9}) {
    World w;
    w.obstacles = {Polygon{{{2.435, -2.145}, {1.789, -0.469}, {0.783, -1.678}}}};
    Body b;
    b.pose = {0.6, -1.35, -2.35};
    b.limits = lim;
    b.radius = 0.22;
    b.wants = Twist{-0.55, turn};
    b.command = {-0.3, turn};
    w.bodies = {b};
    w.run(6.0);
    EXPECT_GT(w.min_clearance, 0.0) << "turning at " << turn;
  }
}

// A neighbour that does not run the filter (it holds its course, or is stopped): the robot
// avoids it alone when told it is not reciprocal.
TEST(BarrierFilter, ANeighbourThatDoesNotTakeItsHalfIsAvoidedAlone) {
  const MotionLimits lim{0.6, 1.5, 0.5, 3.0};
  World w;
  w.bodies = {moving(-4, 0, 0, {4, 0}, lim), moving(4, 0, std::numbers::pi, {-4, 0}, lim)};
  w.bodies[1].filtered = false;
  w.bodies[1].speed = 0.2;  // it comes on, slowly, and never yields
  w.bodies[1].command = {0.2, 0.0};
  // Its own filter would not run; the first robot treats it as it is (not reciprocal), and
  // backs away from it when it cannot stop it.
  w.run(6.0);
  EXPECT_GT(w.min_gap, 0.0);
}

// How stale a neighbour's report is widens the distance kept: the same approach, a report
// 0.4 s old, a larger gap at the stop.
TEST(BarrierFilter, AStaleNeighbourIsKeptFurtherAway) {
  const auto gap_with = [](double uncertainty) {
    SafetyProblem p;
    p.pose = {0, 0, 0};
    p.limits = {0.5, 1.5, 0.5, 3.0};
    p.nominal = {0.5, 0.0};
    p.previous = {0.5, 0.0};
    p.control_dt = 1.0;  // one period reaches every speed: what is allowed shows
    SafetyNeighbour n;
    n.position = {0.85, 0.0};
    n.heading = std::numbers::pi;
    n.uncertainty = uncertainty;
    n.reciprocal = true;
    const std::vector<SafetyNeighbour> near{n};
    p.neighbours = near;
    return barrier_filter(p, {}).command.v;
  };
  // Closer to the limit of what it may do with more uncertainty: a lower speed allowed.
  EXPECT_LT(gap_with(0.05), gap_with(0.0));
  EXPECT_LT(gap_with(0.3), gap_with(0.05));
}

// Already inside the safe distance of a neighbour on one side and an obstacle on the other,
// at full speed: nothing within one period's reach is safe; the robot brakes as hard as it
// may, and says so; never not a number, whatever comes in.
TEST(BarrierFilter, AnInfeasibleStartGivesAStopNeverNaN) {
  SafetyProblem p;
  p.pose = {0, 0, 0};
  p.limits = {0.5, 1.5, 0.5, 3.0};
  p.nominal = {0.5, 0.0};
  p.previous = {0.5, 0.0};
  const std::vector<Obstacle> obstacles{Circle{{0.45, 0.0}, 0.1}};
  p.obstacles = obstacles;
  SafetyNeighbour n;
  n.position = {-0.3, 0.0};
  n.velocity = {0.5, 0.0};  // coming at it from behind
  n.reciprocal = false;
  const std::vector<SafetyNeighbour> near{n};
  p.neighbours = near;
  const SafetyResult r = barrier_filter(p, {});
  EXPECT_TRUE(r.stopped);
  EXPECT_NEAR(r.command.v, 0.5 - 0.5 * p.control_dt, 1e-12);  // the hardest braking
  EXPECT_FALSE(r.binding.empty());

  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [nominal, pose] :
       {std::pair{Twist{nan, 0.0}, Pose2{0, 0, 0}}, std::pair{Twist{0.5, 0.0}, Pose2{nan, 0, 0}},
        std::pair{Twist{0.5, nan}, Pose2{0, 0, nan}}}) {
    SafetyProblem q = p;
    q.nominal = nominal;
    q.pose = pose;
    const SafetyResult s = barrier_filter(q, {});
    EXPECT_TRUE(std::isfinite(s.command.v) && std::isfinite(s.command.w));
    EXPECT_TRUE(s.stopped);
  }
}

// A car cannot turn on the spot: whatever the filter asks keeps |w| <= kappa |v|, and a car
// aimed at a wall stops short of it.
TEST(BarrierFilter, ACarLikeRobotKeepsWithinItsCurvature) {
  const MotionLimits lim{0.8, 1.5, 0.5, 3.0};
  const double kappa = 1.2;
  World w;
  w.bounds = std::make_pair(Vector2d(-10, -10), Vector2d(4, 10));
  w.bodies = {moving(0, 0, 0.3, {20, 0}, lim)};
  w.bodies[0].max_curvature = kappa;
  w.bodies[0].command = {0.8, 0.0};
  for (int k = 0; k < 600; ++k) {
    w.step();
    const Twist& u = w.bodies[0].command;
    ASSERT_LE(std::abs(u.w), kappa * std::abs(u.v) + 1e-9) << "step " << k;
  }
  EXPECT_GT(w.min_clearance, 0.0);
}

// Many robots crossing through one point, each wanting the straight line at full speed: the
// filter alone (no planner) keeps every pair apart.
TEST(BarrierFilter, ACrowdCrossingThroughOnePointKeepsApart) {
  const MotionLimits lim{0.7, 2.0, 0.6, 4.0};
  World w;
  const int n = 10;
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * std::numbers::pi * k / n;
    const Vector2d p = 4.0 * Vector2d(std::cos(a), std::sin(a));
    w.bodies.push_back(moving(p.x(), p.y(), a + std::numbers::pi, -p, lim, 0.25));
  }
  w.run(20.0);
  EXPECT_GT(w.min_gap, 0.0);
  EXPECT_TRUE(w.finite);
}

}  // namespace
}  // namespace robocoop::behaviours
