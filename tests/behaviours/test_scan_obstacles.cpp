#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <vector>

#include "robocoop/behaviours/perception/scan_obstacles.hpp"

namespace robocoop::behaviours {
namespace {

using Eigen::Vector2d;
constexpr double pi = std::numbers::pi;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

// --- A scan simulated by exact ray casting ---------------------------------------------------

struct Segment {
  Vector2d a, b;
};

struct Scene {
  std::vector<Circle> circles;
  std::vector<Segment> segments;
  void add_polygon(const std::vector<Vector2d>& v) {
    for (std::size_t i = 0; i < v.size(); ++i) segments.push_back({v[i], v[(i + 1) % v.size()]});
  }
};

// Distance along the unit ray o + t d to the circle, if it is hit ahead.
std::optional<double> ray_circle(const Vector2d& o, const Vector2d& d, const Circle& c) {
  const Vector2d f = o - c.center;
  const double b = f.dot(d);
  const double disc = b * b - (f.squaredNorm() - c.radius * c.radius);
  if (disc < 0.0) return std::nullopt;
  const double s = std::sqrt(disc);
  if (-b - s > 0.0) return -b - s;
  if (-b + s > 0.0) return -b + s;
  return std::nullopt;
}

double cross(const Vector2d& u, const Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

std::optional<double> ray_segment(const Vector2d& o, const Vector2d& d, const Segment& s) {
  const Vector2d e = s.b - s.a;
  const double den = cross(d, e);
  if (std::abs(den) < 1e-15) return std::nullopt;
  const Vector2d w = s.a - o;
  const double t = cross(w, e) / den;
  const double u = cross(w, d) / den;
  if (t > 0.0 && u >= 0.0 && u <= 1.0) return t;
  return std::nullopt;
}

struct Sensor {
  int beams = 360;
  double range_max = 4.0;
  double noise = 0.01;
  double angle_min = -pi;
  double increment() const { return 2.0 * pi / beams; }
};

// Like the simulator: the nearest hit plus Gaussian noise, clamped to [0, range_max]; a miss
// reads range_max.
std::vector<double> simulate(const Scene& scene, const Pose2& pose, const Sensor& sensor,
                             unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> ranges;
  const Vector2d o(pose.x, pose.y);
  for (int k = 0; k < sensor.beams; ++k) {
    const double a = pose.theta + sensor.angle_min + k * sensor.increment();
    const Vector2d d(std::cos(a), std::sin(a));
    double r = sensor.range_max;
    for (const Circle& c : scene.circles)
      if (auto t = ray_circle(o, d, c)) r = std::min(r, *t);
    for (const Segment& s : scene.segments)
      if (auto t = ray_segment(o, d, s)) r = std::min(r, *t);
    if (r < sensor.range_max) r = std::clamp(r + sensor.noise * noise(rng), 0.0, sensor.range_max);
    ranges.push_back(r);
  }
  return ranges;
}

ScanView view(const std::vector<double>& ranges, const Sensor& sensor, bool full = true) {
  return {sensor.angle_min, sensor.increment(), sensor.range_max, ranges, full};
}

std::vector<Circle> circles_of(const std::vector<Obstacle>& obstacles) {
  std::vector<Circle> out;
  for (const Obstacle& o : obstacles)
    if (const Circle* c = std::get_if<Circle>(&o)) out.push_back(*c);
  return out;
}

std::vector<Polygon> segments_of(const std::vector<Obstacle>& obstacles) {
  std::vector<Polygon> out;
  for (const Obstacle& o : obstacles)
    if (const Polygon* p = std::get_if<Polygon>(&o)) out.push_back(*p);
  return out;
}

double line_distance(const Vector2d& p, const Vector2d& a, const Vector2d& b) {
  return std::abs(cross(b - a, p - a)) / (b - a).norm();
}

bool all_finite(const std::vector<Obstacle>& obstacles) {
  for (const Obstacle& o : obstacles) {
    if (const Circle* c = std::get_if<Circle>(&o)) {
      if (!c->center.allFinite() || !std::isfinite(c->radius) || c->radius < 0.0) return false;
    } else {
      const Polygon& p = std::get<Polygon>(o);
      if (p.vertices.empty()) return false;
      for (const Vector2d& v : p.vertices)
        if (!v.allFinite()) return false;
    }
  }
  return true;
}

double clearance(const Vector2d& from, const std::vector<Obstacle>& obstacles) {
  double best = inf;
  for (const Obstacle& o : obstacles) best = std::min(best, signed_distance(from, o));
  return best;
}

std::vector<Vector2d> arc(const Vector2d& c, double r, double from, double to, int n) {
  std::vector<Vector2d> pts;
  for (int i = 0; i < n; ++i) {
    const double a = from + (to - from) * i / (n - 1);
    pts.push_back(c + r * Vector2d(std::cos(a), std::sin(a)));
  }
  return pts;
}

// --- 1. One circle, full 360-beam scan -------------------------------------------------------

TEST(ScanObstacles, CircleAtTwoMetresIsFoundWithinFiveCentimetres) {
  const Scene scene{{Circle{{2.0, 0.0}, 0.5}}, {}};
  const Sensor sensor;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const auto ranges = simulate(scene, {}, sensor, seed);
    const auto obstacles = obstacles_from_scan(view(ranges, sensor), {}, {});
    ASSERT_EQ(obstacles.size(), 1u) << "seed " << seed;
    const auto circles = circles_of(obstacles);
    ASSERT_EQ(circles.size(), 1u) << "seed " << seed;
    EXPECT_LT((circles[0].center - Vector2d(2.0, 0.0)).norm(), 0.05) << "seed " << seed;
    EXPECT_NEAR(circles[0].radius, 0.5, 0.05) << "seed " << seed;
  }
}

TEST(ScanObstacles, CircleIsPlacedInTheWorldFrameFromAnOffsetTurnedPose) {
  const Pose2 pose{1.5, -0.7, 2.3};
  const double bearing = 0.4;  // world direction from the robot to the obstacle
  const Vector2d truth =
      Vector2d(pose.x, pose.y) + 2.0 * Vector2d(std::cos(bearing), std::sin(bearing));
  const Scene scene{{Circle{truth, 0.5}}, {}};
  const Sensor sensor;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto ranges = simulate(scene, pose, sensor, seed);
    const auto circles = circles_of(obstacles_from_scan(view(ranges, sensor), pose, {}));
    ASSERT_EQ(circles.size(), 1u);
    EXPECT_LT((circles[0].center - truth).norm(), 0.05);
    EXPECT_NEAR(circles[0].radius, 0.5, 0.05);
  }
  // The same scan placed with the wrong heading lands elsewhere: the pose is really used.
  const auto ranges = simulate(scene, pose, sensor, 1);
  const auto wrong =
      circles_of(obstacles_from_scan(view(ranges, sensor), {pose.x, pose.y, 0.0}, {}));
  ASSERT_EQ(wrong.size(), 1u);
  EXPECT_GT((wrong[0].center - truth).norm(), 1.0);
}

// --- 2. Two circles --------------------------------------------------------------------------

TEST(ScanObstacles, TwoCirclesAreTwoClustersAndTwoCircles) {
  const Circle a{{2.0, 1.0}, 0.4}, b{{-1.0, -2.0}, 0.5};
  const Scene scene{{a, b}, {}};
  const Sensor sensor;
  const auto ranges = simulate(scene, {}, sensor, 3);
  EXPECT_EQ(cluster_scan(view(ranges, sensor), {}).size(), 2u);
  const auto obstacles = obstacles_from_scan(view(ranges, sensor), {}, {});
  const auto circles = circles_of(obstacles);
  ASSERT_EQ(obstacles.size(), 2u);
  ASSERT_EQ(circles.size(), 2u);
  for (const Circle& truth : {a, b}) {
    const Circle& near =
        (circles[0].center - truth.center).norm() < (circles[1].center - truth.center).norm()
            ? circles[0]
            : circles[1];
    EXPECT_LT((near.center - truth.center).norm(), 0.05);
    EXPECT_NEAR(near.radius, truth.radius, 0.05);
  }
}

// --- 3. A straight wall ----------------------------------------------------------------------

TEST(ScanObstacles, WallGivesSegmentsOnItsLineAndNoCircle) {
  const Vector2d w0(1.5, -2.5), w1(1.5, 2.5);
  Scene scene;
  scene.segments.push_back({w0, w1});
  const Sensor sensor;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const auto ranges = simulate(scene, {}, sensor, seed);
    const auto obstacles = obstacles_from_scan(view(ranges, sensor), {}, {});
    EXPECT_TRUE(circles_of(obstacles).empty());
    const auto segments = segments_of(obstacles);
    ASSERT_FALSE(segments.empty());
    ASSERT_EQ(segments.size(), obstacles.size());
    double low = inf, high = -inf;
    for (const Polygon& s : segments) {
      ASSERT_EQ(s.vertices.size(), 2u);
      for (const Vector2d& v : s.vertices) {
        EXPECT_LT(line_distance(v, w0, w1), 0.05);
        low = std::min(low, v.y());
        high = std::max(high, v.y());
      }
    }
    // The whole wall is covered, to about the last beam's spacing along it (~0.1 m).
    EXPECT_LT(low, -2.35);
    EXPECT_GT(high, 2.35);
    // And the robot's clearance to it is the wall's distance.
    EXPECT_NEAR(clearance({0.0, 0.0}, obstacles), 1.5, 0.03);
  }
  // Without noise the wall is one segment.
  Sensor exact = sensor;
  exact.noise = 0.0;
  const auto ranges = simulate(scene, {}, exact, 1);
  EXPECT_EQ(segments_of(obstacles_from_scan(view(ranges, exact), {}, {})).size(), 1u);
}

// --- 4. A corner seen from outside -----------------------------------------------------------

TEST(ScanObstacles, CornerGivesTwoSegmentsMeetingAtIt) {
  // A square turned 45 degrees, a corner toward the robot: two faces visible.
  const Vector2d tip(1.5, 0.0), left(2.5, 1.0), back(3.5, 0.0), right(2.5, -1.0);
  Scene scene;
  scene.add_polygon({tip, left, back, right});
  const Sensor sensor;
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const auto ranges = simulate(scene, {}, sensor, seed);
    const auto obstacles = obstacles_from_scan(view(ranges, sensor), {}, {});
    EXPECT_TRUE(circles_of(obstacles).empty()) << "seed " << seed;
    const auto segments = segments_of(obstacles);
    ASSERT_EQ(segments.size(), 2u) << "seed " << seed;
    // In beam order (counter-clockwise from -pi): the right face, then the left one.
    const Polygon& first = segments[0];
    const Polygon& second = segments[1];
    EXPECT_LT((first.vertices[1] - tip).norm(), 0.05);
    EXPECT_LT((second.vertices[0] - tip).norm(), 0.05);
    EXPECT_LT((first.vertices[1] - second.vertices[0]).norm(), 1e-12);  // they meet
    for (const Vector2d& v : first.vertices) EXPECT_LT(line_distance(v, tip, right), 0.05);
    for (const Vector2d& v : second.vertices) EXPECT_LT(line_distance(v, tip, left), 0.05);
    // The far ends, to about the beam spacing along a face seen at 23 degrees (0.12 m).
    EXPECT_LT((first.vertices[0] - right).norm(), 0.15);
    EXPECT_LT((second.vertices[1] - left).norm(), 0.15);
  }
}

// --- 5. Wrap-around --------------------------------------------------------------------------

TEST(ScanObstacles, ObstacleAcrossTheFirstBeamIsOneCluster) {
  const Scene scene{{Circle{{-2.0, 0.0}, 0.5}}, {}};
  const Sensor sensor;  // beam 0 at -pi points right at it
  const auto ranges = simulate(scene, {}, sensor, 4);
  ASSERT_LT(ranges.front(), sensor.range_max);
  ASSERT_LT(ranges.back(), sensor.range_max);

  const auto clusters = cluster_scan(view(ranges, sensor), {});
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_FALSE(clusters[0].closed);
  // Every return, starting before the wrap (at -14 degrees) and ending after it (at +14).
  std::size_t returns = 0;
  for (double r : ranges) returns += r < sensor.range_max ? 1 : 0;
  EXPECT_EQ(clusters[0].points.size(), returns);
  EXPECT_EQ(clusters[0].beams.front(), 346u);
  EXPECT_EQ(clusters[0].beams.back(), 14u);
  const auto circles = circles_of(obstacles_from_scan(view(ranges, sensor), {}, {}));
  ASSERT_EQ(circles.size(), 1u);
  EXPECT_LT((circles[0].center - Vector2d(-2.0, 0.0)).norm(), 0.05);
  EXPECT_NEAR(circles[0].radius, 0.5, 0.05);

  // Not a full circle: the ends are not neighbours, two clusters.
  EXPECT_EQ(cluster_scan(view(ranges, sensor, false), {}).size(), 2u);
}

TEST(ScanObstacles, FullCircleLayoutIsRecognised) {
  EXPECT_TRUE(is_full_circle(24, 2.0 * pi / 24));
  EXPECT_TRUE(is_full_circle(360, -2.0 * pi / 360));
  EXPECT_FALSE(is_full_circle(24, pi / 23));  // a half-circle field of view
  EXPECT_FALSE(is_full_circle(0, 1.0));
  EXPECT_FALSE(is_full_circle(24, 0.0));
  EXPECT_FALSE(is_full_circle(24, nan));
}

// --- 6. Nothing, and inputs that must not break anything -------------------------------------

TEST(ScanObstacles, NothingInRangeGivesNothing) {
  const Scene scene{{Circle{{6.0, 0.0}, 0.5}}, {}};
  const Sensor sensor;
  const auto ranges = simulate(scene, {}, sensor, 1);
  EXPECT_TRUE(cluster_scan(view(ranges, sensor), {}).empty());
  EXPECT_TRUE(obstacles_from_scan(view(ranges, sensor), {}, {}).empty());
}

TEST(ScanObstacles, RobotInsideARingIsSurroundedByAClosedChain) {
  const std::vector<double> ring(360, 1.0);  // every beam returns at 1 m
  const Sensor sensor;
  const auto clusters = cluster_scan(view(ring, sensor), {});
  ASSERT_EQ(clusters.size(), 1u);
  EXPECT_TRUE(clusters[0].closed);
  const auto obstacles = obstacles_from_scan(view(ring, sensor), {}, {});
  EXPECT_TRUE(circles_of(obstacles).empty());  // seen from inside: not an obstacle's outside
  EXPECT_TRUE(all_finite(obstacles));
  // Walls all round, no gap: every direction is blocked within 1 m.
  EXPECT_NEAR(clearance({0.0, 0.0}, obstacles), 1.0, 0.05);
  for (int k = 0; k < 72; ++k) {
    const double a = 2.0 * pi * k / 72;
    EXPECT_LT(clearance(1.0 * Vector2d(std::cos(a), std::sin(a)), obstacles), 0.05);
  }
}

TEST(ScanObstacles, DegenerateScansGiveFiniteObstacles) {
  const ScanPerceptionParams defaults;
  const std::vector<double> none;
  const std::vector<double> misses(24, 3.0);
  const std::vector<double> junk{nan, inf, -inf, -1.0, 0.0, 3.0, 5.0, 1.0, nan, 1.0, 1.0};
  const std::vector<double> some{1.0, 1.01, 1.02, 2.0, 2.0, 2.01, 1.0, 1.0, 1.0, 1.0};
  const std::vector<double> one{1.0};
  const std::vector<double> huge{1e300, 1e300, 1e300, 2e300, 1e-300, 1e-300};
  struct Case {
    ScanView scan;
    std::size_t at_least;  // obstacles expected
  };
  const std::vector<Case> cases{
      {{-pi, 2.0 * pi / 24, 3.0, none, true}, 0}, {{-pi, 2.0 * pi / 24, 3.0, misses, true}, 0},
      {{-pi, 0.1, 3.0, junk, true}, 1},           {{-pi, 0.1, 3.0, junk, false}, 1},
      {{0.0, 0.0, 3.0, some, false}, 1},  // increment 0: every beam along one ray
      {{0.0, 0.0, 3.0, some, true}, 1},           {{0.0, 0.0, 3.0, one, false}, 1},
      {{0.0, 2.0 * pi, 3.0, one, true}, 1},  // one beam, "full circle"
      {{0.0, 1e300, 3.0, some, true}, 0},         {{nan, 0.1, 3.0, some, false}, 0},
      {{0.0, nan, 3.0, some, false}, 0},          {{0.0, inf, 3.0, some, false}, 0},
      {{0.0, 0.1, nan, some, false}, 0},          {{0.0, 0.1, inf, huge, false}, 0},
      {{0.0, 0.1, -1.0, some, false}, 0},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const auto obstacles = obstacles_from_scan(cases[i].scan, {}, defaults);
    EXPECT_TRUE(all_finite(obstacles)) << "case " << i;
    EXPECT_GE(obstacles.size(), cases[i].at_least) << "case " << i;
    // A non-finite pose: nothing can be placed, nothing non-finite is returned.
    EXPECT_TRUE(all_finite(obstacles_from_scan(cases[i].scan, {nan, 0.0, 0.0}, defaults)));
    EXPECT_TRUE(all_finite(obstacles_from_scan(cases[i].scan, {0.0, 0.0, inf}, defaults)));
  }
  EXPECT_TRUE(obstacles_from_scan({0.0, 0.1, 3.0, some, false}, {nan, 0.0, 0.0}, defaults).empty());
}

TEST(ScanObstacles, RandomScansAndParametersGiveFiniteObstacles) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double specials[] = {nan, inf, -inf, 0.0, -0.5, 1e-300, 1e300};
  for (int trial = 0; trial < 300; ++trial) {
    const int beams = static_cast<int>(u(rng) * 80);
    std::vector<double> ranges;
    double r = 0.2 + 2.5 * u(rng);
    for (int k = 0; k < beams; ++k) {
      const double pick = u(rng);
      if (pick < 0.1) {
        ranges.push_back(specials[static_cast<int>(u(rng) * 7) % 7]);
      } else if (pick < 0.3) {
        ranges.push_back(3.0);  // a miss
      } else {
        r = std::clamp(r + 0.2 * (u(rng) - 0.5), 0.05, 2.9);  // a surface, with jumps
        if (u(rng) < 0.1) r = 0.2 + 2.5 * u(rng);
        ranges.push_back(r);
      }
    }
    const double inc = trial % 3 == 0 ? 2.0 * pi / std::max(beams, 1) : (u(rng) - 0.5);
    const ScanView scan{-pi, inc, 3.0, ranges, trial % 2 == 0};
    ScanPerceptionParams p;
    if (trial % 5 == 1) {
      p.noise_std = -1.0;
      p.line_tolerance = nan;
      p.min_points = -4;
      p.max_circle_radius = inf;
      p.cluster_gap = nan;
    } else if (trial % 5 == 2) {
      p.noise_std = 0.0;
      p.min_points = 1000;
      p.point_radius = -1.0;
      p.max_radius_std = inf;
      p.circle_tolerance = inf;
    } else if (trial % 5 == 3) {
      p.noise_std = 0.2;
      p.cluster_gap = 10.0;
      p.line_tolerance = 0.0;
      p.max_circle_radius = 0.0;
    }
    const Pose2 pose{10.0 * (u(rng) - 0.5), 10.0 * (u(rng) - 0.5), 10.0 * (u(rng) - 0.5)};
    const auto obstacles = obstacles_from_scan(scan, pose, p);
    ASSERT_TRUE(all_finite(obstacles)) << "trial " << trial;
    for (const Obstacle& o : obstacles) {
      if (const Polygon* s = std::get_if<Polygon>(&o)) {
        ASSERT_EQ(s->vertices.size(), 2u);
      }
    }
  }
}

// --- 7. A segment as a 2-vertex Polygon with the planner's distances -------------------------

TEST(ScanObstacles, TwoVertexPolygonIsASegmentForSignedDistance) {
  const Polygon horizontal{{{0.0, 0.0}, {2.0, 0.0}}};
  const Polygon diagonal{{{1.0, 1.0}, {3.0, 3.0}}};
  struct Probe {
    const Polygon* shape;
    Vector2d p;
    double distance;
    Vector2d gradient;
  };
  const double h = std::sqrt(0.5);
  const std::vector<Probe> probes{
      {&horizontal, {1.0, 1.0}, 1.0, {0.0, 1.0}},
      {&horizontal, {1.0, -0.5}, 0.5, {0.0, -1.0}},
      {&horizontal, {3.0, 0.0}, 1.0, {1.0, 0.0}},  // on the line, beyond an end
      {&horizontal, {-1.0, -1.0}, std::sqrt(2.0), {-h, -h}},
      {&horizontal, {0.5, 1e-9}, 1e-9, {0.0, 1.0}},
      {&diagonal, {3.0, 1.0}, std::sqrt(2.0), {h, -h}},
      {&diagonal, {0.0, 2.0}, std::sqrt(2.0), {-h, h}},
      {&diagonal, {4.0, 4.0}, std::sqrt(2.0), {h, h}},
  };
  for (const Probe& q : probes) {
    EXPECT_NEAR(signed_distance(q.p, *q.shape), q.distance, 1e-12);
    const Distance d = signed_distance_with_gradient(q.p, *q.shape);
    EXPECT_NEAR(d.value, q.distance, 1e-12);
    EXPECT_NEAR((d.gradient - q.gradient).norm(), 0.0, 1e-9);
    // And through the planner's Obstacle variant.
    const Obstacle o = *q.shape;
    EXPECT_NEAR(signed_distance(q.p, o), q.distance, 1e-12);
    EXPECT_NEAR(signed_distance_with_gradient(q.p, o).value, q.distance, 1e-12);
  }
  // On the segment itself the distance is 0 (not negative beyond rounding), the gradient a unit.
  const Distance on = signed_distance_with_gradient({1.0, 0.0}, horizontal);
  EXPECT_EQ(on.value, 0.0);
  EXPECT_NEAR(on.gradient.norm(), 1.0, 1e-12);
  // The gradient is the distance's: a finite difference agrees, off the segment.
  const Vector2d p(0.7, 0.4), e(1e-6, 0.0), f(0.0, 1e-6);
  const Distance d = signed_distance_with_gradient(p, diagonal);
  EXPECT_NEAR((signed_distance(p + e, diagonal) - signed_distance(p - e, diagonal)) / 2e-6,
              d.gradient.x(), 1e-6);
  EXPECT_NEAR((signed_distance(p + f, diagonal) - signed_distance(p - f, diagonal)) / 2e-6,
              d.gradient.y(), 1e-6);
}

// --- The default coarse sensor: what the planner needs ---------------------------------------

TEST(ScanObstacles, CoarseSensorGivesTheClearanceToAMetreCircle) {
  const Scene scene{{Circle{{2.0, 0.0}, 1.0}}, {}};
  const Sensor sensor{24, 3.0, 0.01};
  std::mt19937 headings(2);
  std::uniform_real_distribution<double> heading(-pi, pi);
  for (unsigned seed = 1; seed <= 50; ++seed) {
    const Pose2 pose{0.0, 0.0, heading(headings)};  // beams fall differently on it each time
    const auto ranges = simulate(scene, pose, sensor, seed);
    const auto obstacles = obstacles_from_scan(view(ranges, sensor), pose, {});
    ASSERT_FALSE(obstacles.empty()) << "seed " << seed;
    EXPECT_NEAR(clearance({0.0, 0.0}, obstacles), 1.0, 0.15) << "seed " << seed;
  }
}

// --- The pieces on their own -----------------------------------------------------------------

TEST(ClusterScan, MissesAndRangeJumpsSeparateClusters) {
  // 0.01 rad apart: at 1 m the beams are 1 cm apart, the 1 m jump separates.
  const std::vector<double> r{1.0, 1.0, 1.0, 5.0, 1.0, 1.0, 2.0, 2.0, nan, 2.0};
  const auto clusters = cluster_scan({0.0, 0.01, 5.0, r, false}, {});
  ASSERT_EQ(clusters.size(), 4u);
  EXPECT_EQ(clusters[0].beams, (std::vector<std::size_t>{0, 1, 2}));
  EXPECT_EQ(clusters[1].beams, (std::vector<std::size_t>{4, 5}));
  EXPECT_EQ(clusters[2].beams, (std::vector<std::size_t>{6, 7}));
  EXPECT_EQ(clusters[3].beams, (std::vector<std::size_t>{9}));
  EXPECT_NEAR((clusters[1].points[0] - Vector2d(std::cos(0.04), std::sin(0.04))).norm(), 0.0,
              1e-12);
}

TEST(ClusterScan, GapGrowsWithTheBeamSpacing) {
  // Two returns 0.5 m apart at 2 m: apart at a fine spacing, one surface at 15 degrees.
  const double fine = 0.01, coarse = pi / 12;
  const std::vector<double> r{2.0, 2.5};
  EXPECT_EQ(cluster_scan({0.0, fine, 3.0, r, false}, {}).size(), 2u);
  EXPECT_EQ(cluster_scan({0.0, coarse, 3.0, r, false}, {}).size(), 1u);
}

TEST(FitCircle, ExactArcIsRecovered) {
  const auto pts = arc({1.0, -2.0}, 0.7, 0.3, 0.3 + pi / 2, 12);
  const auto fit = fit_circle(pts);
  ASSERT_TRUE(fit);
  EXPECT_NEAR((fit->circle.center - Vector2d(1.0, -2.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(fit->circle.radius, 0.7, 1e-9);
  EXPECT_LT(fit->rms, 1e-9);
}

TEST(FitCircle, GeometricFitOnANoisyHalfCircle) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, 0.01);
  auto pts = arc({0.0, 0.0}, 1.0, 0.0, pi, 40);
  for (Vector2d& p : pts) p *= 1.0 + n(rng);
  const auto fit = fit_circle(pts, 0.01);
  ASSERT_TRUE(fit);
  EXPECT_LT(fit->circle.center.norm(), 0.02);
  EXPECT_NEAR(fit->circle.radius, 1.0, 0.02);
  EXPECT_NEAR(fit->rms, 0.01, 0.004);
  EXPECT_LT(fit->radius_std, 0.01);
  // It is the geometric fit, not the algebraic one: no nearby circle has smaller sum of
  // squared distances.
  auto cost = [&](const Circle& c) {
    double sum = 0.0;
    for (const Vector2d& p : pts) sum += std::pow((p - c.center).norm() - c.radius, 2);
    return sum;
  };
  const Circle& best = fit->circle;
  for (double step : {-1e-4, 1e-4}) {
    EXPECT_GE(cost({best.center + Vector2d(step, 0.0), best.radius}), cost(best));
    EXPECT_GE(cost({best.center + Vector2d(0.0, step), best.radius}), cost(best));
    EXPECT_GE(cost({best.center, best.radius + step}), cost(best));
  }
}

TEST(FitCircle, ShortArcIsFlaggedIllConditioned) {
  // 10 points, 1 cm noise, on arcs of 10 and 20 degrees of a 1 m circle: the sagitta (4 and
  // 15 mm) is about the noise, the radius is not determined. Either no fit (indistinguishable
  // from a line) or one whose radius_std says so.
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0.0, 0.01);
  int fitted = 0;
  for (double degrees : {10.0, 20.0}) {
    for (int trial = 0; trial < 5; ++trial) {
      auto pts = arc({0.0, 0.0}, 1.0, 0.0, degrees * pi / 180.0, 10);
      for (Vector2d& p : pts) p *= 1.0 + n(rng);
      const auto fit = fit_circle(pts, 0.01);
      if (!fit) continue;
      ++fitted;
      const ScanPerceptionParams p;
      EXPECT_GT(fit->radius_std,
                std::min(p.max_radius_std, p.max_relative_radius_std * fit->circle.radius))
          << degrees << " degrees";
    }
  }
  EXPECT_GT(fitted, 0);  // the radius_std path itself is exercised
  // A long arc of the same points' count and noise is well determined.
  auto long_arc = arc({0.0, 0.0}, 1.0, 0.0, 2.0, 10);
  for (Vector2d& p : long_arc) p *= 1.0 + n(rng);
  const auto good = fit_circle(long_arc, 0.01);
  ASSERT_TRUE(good);
  EXPECT_LT(good->radius_std, 0.03);
  EXPECT_NEAR(good->circle.radius, 1.0, 0.05);
}

TEST(ClusterObstacles, ShortArcSeenFromOutsideIsNotBelievedACircle) {
  // 10 returns on 10 or 20 degrees of a 1 m circle at 2 m, 1 cm noise: whatever curvature the
  // noise gives them, not a circle (segments instead), though bulging toward the sensor.
  std::mt19937 rng(8);
  std::normal_distribution<double> n(0.0, 0.01);
  const Vector2d centre(2.0, 0.0);
  for (double degrees : {10.0, 20.0}) {
    const double half = 0.5 * degrees * pi / 180.0;
    for (int trial = 0; trial < 20; ++trial) {
      ScanCluster cluster;
      cluster.points = arc(centre, 1.0, pi - half, pi + half, 10);
      for (Vector2d& p : cluster.points) p = centre + (p - centre) * (1.0 + n(rng));
      const auto obstacles = cluster_obstacles(cluster, 0.01, {});
      EXPECT_TRUE(circles_of(obstacles).empty()) << degrees << " degrees, trial " << trial;
      EXPECT_FALSE(segments_of(obstacles).empty());
    }
  }
}

TEST(FitCircle, NoCircleThroughTooFewCollinearOrCoincidentPoints) {
  const std::vector<Vector2d> two{{0.0, 0.0}, {1.0, 1.0}};
  const std::vector<Vector2d> line{{0.0, 0.0}, {1.0, 1.0}, {2.0, 2.0}, {3.0, 3.0}};
  const std::vector<Vector2d> same(5, Vector2d(1.0, 2.0));
  EXPECT_FALSE(fit_circle(two));
  EXPECT_FALSE(fit_circle(line));
  EXPECT_FALSE(fit_circle(same));
  EXPECT_FALSE(fit_circle(std::vector<Vector2d>{}));
}

TEST(SplitAndMerge, ThreeSidesOfASquareAreThreeSegmentsMeetingAtItsCorners) {
  std::vector<Vector2d> chain;
  for (int i = 0; i <= 20; ++i) chain.emplace_back(0.0, 0.05 * i);        // (0,0) -> (0,1)
  for (int i = 1; i <= 20; ++i) chain.emplace_back(0.05 * i, 1.0);        // -> (1,1)
  for (int i = 1; i <= 20; ++i) chain.emplace_back(1.0, 1.0 - 0.05 * i);  // -> (1,0)
  const auto segments = split_and_merge(chain, 0.01);
  ASSERT_EQ(segments.size(), 3u);
  const Vector2d corners[] = {{0.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}, {1.0, 0.0}};
  for (std::size_t s = 0; s < 3; ++s) {
    ASSERT_EQ(segments[s].vertices.size(), 2u);
    EXPECT_NEAR((segments[s].vertices[0] - corners[s]).norm(), 0.0, 1e-9);
    EXPECT_NEAR((segments[s].vertices[1] - corners[s + 1]).norm(), 0.0, 1e-9);
  }
}

TEST(SplitAndMerge, ClosedLoopIsClosedAndShortChainsAreHandled) {
  std::vector<Vector2d> square;
  for (int i = 0; i < 10; ++i) square.emplace_back(0.1 * i, 0.0);
  for (int i = 0; i < 10; ++i) square.emplace_back(1.0, 0.1 * i);
  for (int i = 0; i < 10; ++i) square.emplace_back(1.0 - 0.1 * i, 1.0);
  for (int i = 0; i < 10; ++i) square.emplace_back(0.0, 1.0 - 0.1 * i);
  const auto loop = split_and_merge(square, 0.01, true);
  ASSERT_EQ(loop.size(), 4u);
  for (std::size_t s = 0; s < 4; ++s)
    EXPECT_NEAR((loop[s].vertices[1] - loop[(s + 1) % 4].vertices[0]).norm(), 0.0, 1e-12);
  // Two points: the segment between them; one or none: nothing.
  const std::vector<Vector2d> two{{1.0, 2.0}, {3.0, 2.5}};
  const auto one_segment = split_and_merge(two, 0.01);
  ASSERT_EQ(one_segment.size(), 1u);
  EXPECT_NEAR((one_segment[0].vertices[0] - two[0]).norm(), 0.0, 1e-12);
  EXPECT_NEAR((one_segment[0].vertices[1] - two[1]).norm(), 0.0, 1e-12);
  EXPECT_TRUE(split_and_merge(std::vector<Vector2d>{{1.0, 1.0}}, 0.01).empty());
  EXPECT_TRUE(split_and_merge(std::vector<Vector2d>{}, 0.01).empty());
}

TEST(ClusterObstacles, ConcaveArcIsNotACircle) {
  // An arc round the sensor (the inside of a round room): its centre is on the robot's side.
  ScanCluster cluster;
  cluster.points = arc({0.0, 0.0}, 1.5, -0.5, 0.5, 30);
  const auto obstacles = cluster_obstacles(cluster, 1.0 / 29.0, {});
  EXPECT_TRUE(circles_of(obstacles).empty());
  EXPECT_FALSE(obstacles.empty());
  // The inside of a bowl whose opening faces the robot, the robot outside its circle: the centre
  // is nearer than the points, not an obstacle's outside either.
  ScanCluster bowl;
  bowl.points = arc({2.0, 0.0}, 1.0, -0.6, 0.6, 30);
  EXPECT_TRUE(circles_of(cluster_obstacles(bowl, 0.01, {})).empty());
  // The same arc bulging toward the sensor is one.
  ScanCluster convex;
  convex.points = arc({3.0, 0.0}, 1.5, pi - 0.5, pi + 0.5, 30);
  const auto circles = circles_of(cluster_obstacles(convex, 0.02, {}));
  ASSERT_EQ(circles.size(), 1u);
  EXPECT_NEAR(circles[0].radius, 1.5, 1e-6);
}

TEST(ClusterObstacles, LoneReturnIsASmallCircleJustBehindIt) {
  ScanCluster cluster;
  cluster.points = {Vector2d(1.2, 0.9)};  // 1.5 m away
  const ScanPerceptionParams p;
  const auto obstacles = cluster_obstacles(cluster, 2.0 * pi / 24, p);
  const auto circles = circles_of(obstacles);
  ASSERT_EQ(obstacles.size(), 1u);
  ASSERT_EQ(circles.size(), 1u);
  // Its near side is at the return: the clearance along the beam is the range.
  EXPECT_NEAR(signed_distance(Vector2d::Zero(), circles[0]), 1.5, 1e-12);
  EXPECT_GE(circles[0].radius, p.point_radius);
  EXPECT_NEAR(circles[0].radius, 0.5 * 1.5 * 2.0 * pi / 24, 1e-12);  // half the beam spacing
}

}  // namespace
}  // namespace robocoop::behaviours
