// The flatness planner end to end (planning/flatness_planner.hpp) on small problems: every
// returned section is checked densely (ten times the constraint samples) through the flatness
// formulas, independently of the planner's own check.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

#include "robocoop/behaviours/planning/flatness_planner.hpp"
#include "robocoop/behaviours/planning/guide.hpp"
#include "planning_test_support.hpp"

namespace robocoop::behaviours {
namespace {

using Eigen::Vector2d;

const MotionLimits kLimits{0.5, 1.5, 0.5, 3.0};

PlanningProblem base_problem() {
  PlanningProblem p;
  p.start = 3.0;  // not 0: times are absolute
  p.horizon = 2.0;
  p.update_period = 0.5;
  p.radius = 0.2;
  p.limits = kLimits;
  p.from = {{0.0, 0.0, 0.0}, {0.3, 0.2}};
  p.goal = Vector2d(6.0, 0.0);
  return p;
}

Polygon square(const Vector2d& c, double half) {
  return Polygon{{c + Vector2d(-half, -half), c + Vector2d(half, -half), c + Vector2d(half, half), c + Vector2d(-half, half)}};
}

// The section at 140 points (10 x the default 14 samples), through flat_at and the flatness
// formulas.
struct Dense {
  std::vector<double> t;
  std::vector<FlatOutput> f;
  std::vector<UnicycleState> u;
  double v = 0, w = 0, dv = 0, dw = 0;  // the largest |.|
  bool finite = true;
};

Dense dense(const Section& s, double fallback, int points = 140) {
  Dense d;
  for (int k = 0; k < points; ++k) {
    const double t = s.start + s.duration * k / (points - 1);
    const FlatOutput f = flat_at(s, t);
    const UnicycleState u = unicycle_from_flat(f, fallback);
    d.t.push_back(t);
    d.f.push_back(f);
    d.u.push_back(u);
    d.finite = d.finite && f.z.allFinite() && f.dz.allFinite() && f.ddz.allFinite() && f.dddz.allFinite() &&
               std::isfinite(u.twist.w) && std::isfinite(u.dw) && std::isfinite(u.pose.theta);
    d.v = std::max(d.v, u.twist.v);
    d.w = std::max(d.w, std::abs(u.twist.w));
    d.dv = std::max(d.dv, std::abs(u.dv));
    d.dw = std::max(d.dw, std::abs(u.dw));
  }
  return d;
}

bool finite_points(const Section& s) {
  for (int i = 0; i < s.count; ++i)
    if (!s.points[static_cast<std::size_t>(i)].allFinite()) return false;
  return std::isfinite(s.duration) && std::isfinite(s.start);
}

void expect_within_limits(const Dense& d, const MotionLimits& lim) {
  EXPECT_LE(d.v, lim.v_max * (1 + 1e-3));
  EXPECT_LE(d.w, lim.w_max * (1 + 1e-3));
  EXPECT_LE(d.dv, lim.a_max * (1 + 1e-2));
  EXPECT_LE(d.dw, lim.dw_max * (1 + 1e-2));
}

void expect_continuity(const Section& s, const PlanningProblem& p) {
  const Reference r = reference_at(s, p.start, p.from.pose.theta);
  EXPECT_NEAR(r.pose.x, p.from.pose.x, 1e-9);
  EXPECT_NEAR(r.pose.y, p.from.pose.y, 1e-9);
  EXPECT_NEAR(wrap_angle(r.pose.theta - p.from.pose.theta), 0.0, 1e-6);
  EXPECT_NEAR(r.twist.v, p.from.twist.v, 1e-9);
  EXPECT_NEAR(r.twist.w, p.from.twist.w, 1e-4);
}

// A neighbour's section: 2 s from `start`, straight and uniform from a to b (8 points evenly
// spread, near enough the Greville abscissae).
Section straight_section(double start, const Vector2d& a, const Vector2d& b) {
  Vector2d pts[8];
  for (int i = 0; i < 8; ++i) pts[i] = a + (b - a) * (i / 7.0);
  return planning_test::spline_section(start, 2.0, pts);
}

TEST(FlatnessPlanner, FreeSpaceMovingStartWithinLimitsAndContinuous) {
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  const PlanningProblem p = base_problem();
  EXPECT_FALSE(planner.final_approach(p));
  const PlanOutcome out = planner.plan(p);
  ASSERT_TRUE(out.solved) << out.failure;
  EXPECT_FALSE(out.final_approach);
  EXPECT_TRUE(out.failure.empty());
  EXPECT_GT(out.evaluations, 0);
  EXPECT_LE(out.evaluations, FlatnessPlannerParams{}.evaluation_budget);
  const Section& s = out.section;
  EXPECT_EQ(s.kind, Section::Kind::spline);
  EXPECT_EQ(s.start, 3.0);
  EXPECT_EQ(s.duration, 2.0);
  EXPECT_FALSE(s.rests_at_end);
  const Dense d = dense(s, 0.0);
  ASSERT_TRUE(d.finite);
  expect_within_limits(d, kLimits);
  expect_continuity(s, p);
  // It makes progress toward the goal (the time cost aims 1.5 m along the goal line).
  EXPECT_GT(d.f.back().z.x(), 0.5);
}

TEST(FlatnessPlanner, FreeSpaceFromRestSetsOffAlongItsHeading) {
  // At rest the heading is carried by z''(0): the section sets off along it, forward.
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  p.from = {{1.0, -1.0, 0.4}, {0.0, 0.0}};
  p.goal = Vector2d(6.0, 1.0);
  const PlanOutcome out = planner.plan(p);
  ASSERT_TRUE(out.solved) << out.failure;
  const Dense d = dense(out.section, 0.4);
  ASSERT_TRUE(d.finite);
  expect_within_limits(d, kLimits);
  const FlatOutput f0 = flat_at(out.section, p.start);
  EXPECT_LT((f0.z - Vector2d(1.0, -1.0)).norm(), 1e-12);
  EXPECT_LT(f0.dz.norm(), 1e-12);  // at rest
  EXPECT_NEAR(wrap_angle(std::atan2(f0.ddz.y(), f0.ddz.x()) - 0.4), 0.0, 1e-2);
  EXPECT_LE(f0.ddz.norm(), kLimits.a_max * (1 + 1e-2));
  // And the early motion goes that way.
  const Vector2d early = d.f[5].z - f0.z;
  EXPECT_GT(early.dot(Vector2d(std::cos(0.4), std::sin(0.4))), 0.0);
}

// From rest among the obstacles of a generated clutter scenario (clutter-205, a robot of radius
// 0.36 m, v_max 0.95 m/s): the straight guesses used to aim 0.7 of the way to the aim, 2 m in
// the 2 s, which from rest at a_max 0.5 m/s^2 (1 m at most) broke the acceleration rows by
// far, and no start converged (the robot stood there failing every period). Bounded by what
// the acceleration allows, the first guess leads to a section.
TEST(FlatnessPlanner, FromRestAmongObstaclesTheGuessesKeepWithinTheAccelerationLimit) {
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  p.start = 40.5;
  p.radius = 0.36;
  p.limits = {0.95, 1.0, 0.5, 3.0};
  p.from = {{3.0683555808130265, -0.3849111214139895, 0.060676907919378076}, {0.0, 1.0}};
  p.goal = Vector2d(4.8495, 2.1271);
  p.aim = Vector2d(4.352777830138212, 1.7887195406498952);
  const std::vector<Obstacle> obs{
      Polygon{{{1.265, -2.489}, {0.162, -2.393}, {0.019, -4.032}, {1.122, -4.128}}},
      Polygon{{{2.257, 1.416}, {1.982, 1.932}, {1.273, 2.18}, {0.577, 1.546}, {0.999, 0.977}, {1.677, 0.628}}},
      Polygon{{{4.28, -0.56}, {4.952, 0.018}, {4.572, 0.817}, {3.587, 0.522}, {3.562, -0.243}}},
      Polygon{{{1.608, 0.375}, {1.541, 1.692}, {0.879, 1.659}, {0.946, 0.341}}},
      Circle{{1.1396, 1.1838}, 0.3808},
      Circle{{3.9315, -3.994}, 0.8978}};
  p.obstacles = obs;
  p.bounds = std::make_pair(Vector2d(-6.9, -6.9), Vector2d(6.9, 6.9));
  const PlanOutcome out = planner.plan(p);
  ASSERT_TRUE(out.solved) << out.failure;
  const Dense d = dense(out.section, p.from.pose.theta);
  ASSERT_TRUE(d.finite);
  // Speed and acceleration within the limits, clear of every obstacle. (From rest the heading
  // is the flat output's z'' or beyond, whose turn rate is not defined while it stands: the
  // section may wait, then set off another way, which a unicycle does by turning in place.)
  EXPECT_LE(d.v, p.limits.v_max * (1 + 1e-3));
  EXPECT_LE(d.dv, p.limits.a_max * (1 + 1e-2));
  EXPECT_LT((d.f.front().z - Vector2d(p.from.pose.x, p.from.pose.y)).norm(), 1e-12);
  for (const FlatOutput& f : d.f)
    for (const Obstacle& o : obs) ASSERT_GE(signed_distance(f.z, o), p.radius);
}

// A robot at 0.3 m/s heading for a circle, a square just beyond it, aiming along the guide's
// way around them (as the robot does with aim_around_obstacles).
struct ObstacleCase {
  FlatnessPlannerParams params;
  PlanningProblem p = base_problem();
  std::vector<Obstacle> obs{Circle{{1.1, 0.05}, 0.25}, square({1.9, -0.55}, 0.25)};
  PlanOutcome out;
  ObstacleCase() {
    p.from = {{0.0, 0.0, 0.0}, {0.3, 0.0}};
    p.obstacles = obs;
    GuideProblem g;
    g.start = {0.0, 0.0};
    g.goal = *p.goal;
    g.obstacles = obs;
    g.clearance = p.radius + params.safety_margin;
    const auto way = guide_path(g);
    p.aim = point_along(way, params.lookahead * p.horizon * p.limits.v_max);
    out = FlatnessPlanner{params}.plan(p);
  }
  double need() const { return p.radius + params.safety_margin; }
  // The smallest clearance over `points` evenly spread points of the section.
  double closest(int points) const {
    double c = 1e9;
    for (const FlatOutput& f : dense(out.section, 0.0, points).f)
      for (const Obstacle& o : obs) c = std::min(c, signed_distance(f.z, o));
    return c;
  }
};

TEST(FlatnessPlanner, KeepsClearOfCircleAndPolygonBetweenStartAndGoal) {
  const ObstacleCase c;
  ASSERT_TRUE(c.out.solved) << c.out.failure;
  const double tol = c.params.tolerance;
  // At the 14 constraint samples the clearance holds to the solver's tolerance (0.1 tolerance,
  // rows in metres) ...
  EXPECT_GE(c.closest(c.params.samples), c.need() - 0.1 * tol - 1e-9);
  // ... and at the 140 dense points to the planner's acceptance (10 tolerance), the deficit
  // being what the planner reports as max_violation.
  const double dense_closest = c.closest(10 * c.params.samples);
  EXPECT_GE(dense_closest, c.need() - 10.0 * tol);
  EXPECT_LE(c.need() - dense_closest, c.out.max_violation + 1e-9);
  // The way around is taken: the section passes the circle on the side of the guide (above).
  const Dense d = dense(c.out.section, 0.0);
  ASSERT_TRUE(d.finite);
  EXPECT_GT(d.f.back().z.y(), 0.3);
  expect_within_limits(d, kLimits);
  expect_continuity(c.out.section, c.p);
}

TEST(FlatnessPlanner, ClearanceBetweenSamplesWithinTheSolverTolerance) {
  // Constraints are checked densely (10 x the samples) on a solved section, within the
  // acceptance of 10 x tolerance on the normalised rows (for clearances: metres, so 1 cm);
  // the safety margin (10 cm) is there to absorb it.
  const ObstacleCase c;
  ASSERT_TRUE(c.out.solved) << c.out.failure;
  EXPECT_GE(c.closest(10 * c.params.samples), c.need() - 10 * c.params.tolerance)
      << "planner-reported max_violation " << c.out.max_violation;
  EXPECT_LE(c.out.max_violation, 10 * c.params.tolerance);
}

TEST(FlatnessPlanner, FinalApproachEndsAtRestOnTheGoal) {
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  p.goal = Vector2d(0.6, 0.15);  // 0.62 m < d_ls + T_c v_max = 0.75
  ASSERT_TRUE(planner.final_approach(p));
  const PlanOutcome out = planner.plan(p);
  ASSERT_TRUE(out.solved) << out.failure;
  EXPECT_TRUE(out.final_approach);
  const Section& s = out.section;
  EXPECT_TRUE(s.rests_at_end);
  EXPECT_GE(s.duration, 0.62 / kLimits.v_max - 1e-9);  // no faster than at full speed
  const FlatOutput e = flat_at(s, s.end());
  EXPECT_LT((e.z - *p.goal).norm(), 1e-6);
  EXPECT_LT(e.dz.norm(), 1e-9);
  EXPECT_LT(e.ddz.norm(), 1e-9);
  EXPECT_LT((flat_at(s, s.end() + 5.0).z - *p.goal).norm(), 1e-6);  // and stays there
  const Dense d = dense(s, 0.0);
  ASSERT_TRUE(d.finite);
  expect_within_limits(d, kLimits);
  expect_continuity(s, p);
}

TEST(FlatnessPlanner, FinalApproachArrivesAlongTheGoalHeading) {
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  p.goal = Vector2d(0.6, 0.15);
  p.goal_heading = 0.5;
  const PlanOutcome out = planner.plan(p);
  ASSERT_TRUE(out.solved) << out.failure;
  const Section& s = out.section;
  EXPECT_LT((flat_at(s, s.end()).z - *p.goal).norm(), 1e-6);
  // The tangent over the last part points along the goal heading.
  for (double back : {0.01, 0.03}) {
    const FlatOutput f = flat_at(s, s.end() - back * s.duration);
    ASSERT_GT(f.dz.norm(), 0.0);
    EXPECT_NEAR(wrap_angle(std::atan2(f.dz.y(), f.dz.x()) - 0.5), 0.0, 0.05) << back;
  }
  const Vector2d last = *p.goal - flat_at(s, s.end() - 0.02 * s.duration).z;
  EXPECT_NEAR(wrap_angle(std::atan2(last.y(), last.x()) - 0.5), 0.0, 0.05);
  expect_within_limits(dense(s, 0.0), kLimits);
}

TEST(FlatnessPlanner, StartInsideAnObstacleFailsWithFiniteSection) {
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  const std::vector<Obstacle> obs{Circle{{0.1, 0.0}, 0.3}};
  p.obstacles = obs;
  const PlanOutcome out = planner.plan(p);
  EXPECT_FALSE(out.solved);
  EXPECT_FALSE(out.failure.empty());
  EXPECT_GT(out.max_violation, 10.0 * FlatnessPlannerParams{}.tolerance);
  EXPECT_LE(out.evaluations, FlatnessPlannerParams{}.evaluation_budget);
  EXPECT_TRUE(finite_points(out.section));
  EXPECT_TRUE(dense(out.section, 0.0).finite);
}

TEST(FlatnessPlanner, ANeighbourAlreadyTooCloseIsLeftBehindNotInfeasible) {
  // A neighbour on the robot's own position, staying there: the separation cannot hold at tau,
  // so it is asked from what the start has and grows to the full one by the end of the horizon
  // (as for an obstacle). The section moves off and ends the full separation away; before, the
  // program was infeasible for good and two robots that came too close stood braking.
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  std::vector<PlannedNeighbour> nb(1);
  nb[0].trajectory = braking_section({{0.0, 0.0, 0.0}, {0.0, 0.0}}, 0.0, 0.5, 10.0);
  nb[0].avoid = true;
  p.neighbours = nb;
  const PlanOutcome out = planner.plan(p);
  ASSERT_TRUE(out.solved) << out.failure;
  EXPECT_TRUE(finite_points(out.section));
  EXPECT_TRUE(dense(out.section, 0.0).finite);
  const double full = p.radius + nb[0].radius + FlatnessPlannerParams{}.neighbour_margin;
  const double end = out.section.end();
  EXPECT_GE(flat_at(out.section, end).z.norm(), full - 1e-2);
  // Half way it is at least half as far as the full separation asks (the bound grows linearly).
  EXPECT_GE(flat_at(out.section, out.section.start + 0.5 * out.section.duration).z.norm(), 0.5 * full - 2e-2);
}

TEST(FlatnessPlanner, PlannedStepKeepsSeparationFromAHeadOnNeighbour) {
  const FlatnessPlannerParams params;
  const FlatnessPlanner planner{params};
  PlanningProblem p = base_problem();
  p.from = {{0.0, 0.0, 0.0}, {0.3, 0.0}};
  // The intuitive section first (no neighbours), then the planned one against a neighbour
  // coming the other way along the same line at 0.4 m/s.
  const PlanOutcome intuitive = planner.plan(p);
  ASSERT_TRUE(intuitive.solved) << intuitive.failure;
  const Section other = straight_section(p.start, Vector2d(2.2, 0.05), Vector2d(1.4, 0.05));
  std::vector<PlannedNeighbour> nb{{other, 0.2, true, false}};
  p.neighbours = nb;
  p.intuitive = &intuitive.section;
  // Without replanning, the intuitive section would meet it.
  double closest_intuitive = 1e9;
  for (int k = 0; k < 140; ++k) {
    const double t = p.start + 2.0 * k / 139.0;
    closest_intuitive = std::min(closest_intuitive, (flat_at(intuitive.section, t).z - flat_at(other, t).z).norm());
  }
  ASSERT_LT(closest_intuitive, 0.5);
  const PlanOutcome out = planner.plan(p, &intuitive.section);
  ASSERT_TRUE(out.solved) << out.failure;
  const Dense d = dense(out.section, 0.0);
  ASSERT_TRUE(d.finite);
  const double need = p.radius + 0.2 + params.neighbour_margin;
  double closest = 1e9, deviation = 0.0;
  for (std::size_t k = 0; k < d.t.size(); ++k) {
    closest = std::min(closest, (d.f[k].z - flat_at(other, d.t[k]).z).norm());
    deviation = std::max(deviation, (d.f[k].z - flat_at(intuitive.section, d.t[k]).z).norm());
  }
  EXPECT_GE(closest, need - 1e-3);
  EXPECT_LE(deviation, params.max_deviation + 1e-3);
  expect_within_limits(d, kLimits);
  expect_continuity(out.section, p);
}

// Three neighbours abreast coming at a robot at full speed, closer than it can brake or turn
// from: no section keeps the separation (the planned step fails, and the robot would brake).
// With the separation as a penalty (the navigator's last try, docs/planning.md) a section is
// found; it keeps every limit and starts where the robot is, and it misses less of the
// separation than braking straight does. (The safety layer keeps the robots apart.)
TEST(FlatnessPlanner, SoftSeparationFindsTheSectionThatMissesTheLeast) {
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  p.from = {{0.0, 0.0, 0.0}, {0.5, 0.0}};
  std::vector<PlannedNeighbour> nb;
  for (double y : {-0.45, 0.0, 0.45})
    nb.push_back({straight_section(p.start, Vector2d(1.1, y), Vector2d(0.1, y)), 0.2, true, false});
  p.neighbours = nb;
  const PlanOutcome hard = planner.plan(p);
  ASSERT_FALSE(hard.solved);
  p.soft_separation = true;
  const PlanOutcome soft = planner.plan(p);
  ASSERT_TRUE(soft.solved) << soft.failure;
  const Dense d = dense(soft.section, 0.0);
  ASSERT_TRUE(d.finite);
  expect_within_limits(d, kLimits);
  expect_continuity(soft.section, p);
  const double need = p.radius + 0.2 + FlatnessPlannerParams{}.neighbour_margin;
  const Section brake = braking_section({p.from.pose, p.from.twist}, p.start, kLimits.a_max, 2.0);
  const auto missing = [&](const Section& own) {
    double worst = 0.0;
    for (int k = 0; k < 140; ++k) {
      const double t = p.start + 2.0 * k / 139.0;
      for (const PlannedNeighbour& n : nb)
        worst = std::max(worst, need - (flat_at(own, t).z - flat_at(n.trajectory, t).z).norm());
    }
    return worst;
  };
  EXPECT_LT(missing(soft.section), missing(brake));
}

TEST(Conflicts, CollisionConflictBoundary) {
  // |zi - zj| <= d_sec + 2 v_max T_p; here 0.5 + 2 0.5 2 = 2.5, and |(1.5, 2)| = 2.5 exactly.
  const Vector2d zi(0.0, 0.0), zj(1.5, 2.0);
  EXPECT_TRUE(collision_conflict(zi, zj, 0.5, 0.5, 2.0));   // on the boundary: a conflict
  EXPECT_TRUE(collision_conflict(zj, zi, 0.5, 0.5, 2.0));   // symmetric
  EXPECT_FALSE(collision_conflict(zi, Vector2d(1.5, std::nextafter(2.0, 3.0)), 0.5, 0.5, 2.0));
  EXPECT_FALSE(collision_conflict(zi, zj, 0.5 - 1e-12, 0.5, 2.0));
  EXPECT_TRUE(collision_conflict(zi, zi, 0.0, 0.0, 0.0));   // coincident
  EXPECT_TRUE(collision_conflict(zi, Vector2d(3.0, 0.0), 0.4, 0.5, 2.7));   // 3.0 <= 0.4 + 2.7
  EXPECT_FALSE(collision_conflict(zi, Vector2d(3.0, 0.0), 0.4, 0.5, 2.5));  // 3.0 > 2.9
}

TEST(Conflicts, CommunicationConflictBoundary) {
  // |zi - zj| + 2 v_max T_p >= R_com; here 2.5 + 2 = 4.5.
  const Vector2d zi(1.0, 1.0), zj(2.5, 3.0);
  EXPECT_TRUE(communication_conflict(zi, zj, 4.5, 0.5, 2.0));  // on the boundary: a conflict
  EXPECT_TRUE(communication_conflict(zj, zi, 4.5, 0.5, 2.0));
  EXPECT_FALSE(communication_conflict(zi, zj, std::nextafter(4.5, 5.0), 0.5, 2.0));
  EXPECT_TRUE(communication_conflict(zi, zj, 1.0, 0.5, 2.0));    // already out of range
  EXPECT_FALSE(communication_conflict(zi, zi, 10.0, 0.5, 2.0));  // 0 + 2 < 10
  EXPECT_TRUE(communication_conflict(zi, zi, 2.0, 0.5, 2.0));    // 0 + 2 >= 2
}

TEST(FlatnessPlanner, FinalApproachThreshold) {
  // The final approach starts strictly within d_ls + T_c v_max = 0.5 + 0.25 = 0.75 m.
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  p.goal = Vector2d(0.74, 0.0);
  EXPECT_TRUE(planner.final_approach(p));
  p.goal = Vector2d(0.76, 0.0);
  EXPECT_FALSE(planner.final_approach(p));
  p.goal.reset();
  EXPECT_FALSE(planner.final_approach(p));
}

TEST(FlatnessPlanner, DeterministicControlPoints) {
  // The same problem planned twice (no time cap): bit-identical results.
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  const std::vector<Obstacle> obs{Circle{{1.1, 0.05}, 0.25}};
  p.obstacles = obs;
  const PlanOutcome a = planner.plan(p), b = planner.plan(p);
  ASSERT_TRUE(a.solved) << a.failure;
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(std::memcmp(&a.cost, &b.cost, sizeof(double)), 0);
  EXPECT_EQ(a.section.count, b.section.count);
  for (int i = 0; i < a.section.count; ++i) {
    const Vector2d& pa = a.section.points[static_cast<std::size_t>(i)];
    const Vector2d& pb = b.section.points[static_cast<std::size_t>(i)];
    EXPECT_EQ(std::memcmp(pa.data(), pb.data(), 2 * sizeof(double)), 0) << i;
  }
  // And a separate planner object with the same parameters agrees too.
  const FlatnessPlanner other{FlatnessPlannerParams{}};
  const PlanOutcome c = other.plan(p);
  for (int i = 0; i < a.section.count; ++i)
    EXPECT_EQ(std::memcmp(a.section.points[static_cast<std::size_t>(i)].data(),
                          c.section.points[static_cast<std::size_t>(i)].data(), 2 * sizeof(double)),
              0);
}

TEST(FlatnessPlanner, WarmStartFromThePreviousSection) {
  // Re-planning half a period later from where the previous section says the robot is, warm
  // started by it: still solved, still continuous, still within the limits.
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  const PlanOutcome first = planner.plan(p);
  ASSERT_TRUE(first.solved) << first.failure;
  PlanningProblem q = base_problem();
  q.start = p.start + p.update_period;
  q.from = reference_at(first.section, q.start, 0.0);
  const PlanOutcome second = planner.plan(q, &first.section);
  ASSERT_TRUE(second.solved) << second.failure;
  EXPECT_EQ(second.section.start, q.start);
  expect_continuity(second.section, q);
  expect_within_limits(dense(second.section, 0.0), kLimits);
}

// --- a car-like robot's curvature bound ---------------------------------------------------------

double cross2(const Vector2d& a, const Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// The largest |curvature| over a section at `points` points where the speed is measurable,
// through the car's flatness formulas.
double largest_curvature(const Section& s, int points = 1000) {
  double worst = 0.0;
  for (int k = 0; k < points; ++k) {
    const FlatOutput f = flat_at(s, s.start + s.duration * k / (points - 1));
    if (f.dz.norm() < 0.02) continue;  // near rest the curvature is the straight start's
    worst = std::max(worst, std::abs(car_like_from_flat(f, 0.3, 0.0).curvature));
  }
  return worst;
}

TEST(FlatnessPlanner, CarLikeSectionKeepsWithinItsCurvatureBound) {
  // Toward a goal up to the left, a unicycle's section turns tighter than a car with a 1 m
  // turning radius can: with the bound, the section keeps to it.
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  p.from = {{0.0, 0.0, 0.0}, {0.4, 0.0}};
  p.goal = Vector2d(0.0, 6.0);
  const PlanOutcome free = planner.plan(p);
  ASSERT_TRUE(free.solved) << free.failure;
  EXPECT_GT(largest_curvature(free.section), 1.2);
  p.max_curvature = 1.0;
  const PlanOutcome car = planner.plan(p);
  ASSERT_TRUE(car.solved) << car.failure;
  EXPECT_LE(largest_curvature(car.section), 1.0 * 1.02);
  const Dense d = dense(car.section, 0.0);
  ASSERT_TRUE(d.finite);
  expect_within_limits(d, kLimits);
  expect_continuity(car.section, p);
  // It still turns toward the goal, at its tightest.
  EXPECT_GT(largest_curvature(car.section), 0.8);
}

TEST(FlatnessPlanner, CarLikeSectionFromRestSetsOffStraight) {
  // From rest a car cannot steer its way off (its curvature would have no bound as it starts):
  // the first span is straight along the heading, then it bends within the bound.
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  p.from = {{1.0, -1.0, 0.4}, {0.0, 0.0}};
  p.goal = Vector2d(1.0, 5.0);
  p.max_curvature = 1.5;
  const PlanOutcome out = planner.plan(p);
  ASSERT_TRUE(out.solved) << out.failure;
  const Dense d = dense(out.section, 0.4);
  ASSERT_TRUE(d.finite);
  expect_within_limits(d, kLimits);
  const FlatOutput f0 = flat_at(out.section, p.start);
  const Vector2d h(std::cos(0.4), std::sin(0.4));
  EXPECT_NEAR(cross2(h, f0.ddz), 0.0, 1e-3);
  EXPECT_NEAR(cross2(h, f0.dddz), 0.0, 1e-3);
  EXPECT_GE(h.dot(f0.ddz), 0.0);
  EXPECT_LE(largest_curvature(out.section), 1.5 * 1.02);
  // The first of its five spans is straight.
  for (int k = 1; k <= 10; ++k) {
    const FlatOutput f = flat_at(out.section, p.start + 0.2 * p.horizon * k / 10.0);
    EXPECT_NEAR(cross2(h, f.z - f0.z), 0.0, 1e-3) << k;
  }
}

TEST(FlatnessPlanner, CarLikeFinalApproachWithinItsCurvatureBound) {
  const FlatnessPlanner planner{FlatnessPlannerParams{}};
  PlanningProblem p = base_problem();
  // A goal a car can reach on its way in: 0.2 rad off its heading at 0.7 m (an arc of
  // curvature 0.6 at least).
  p.from = {{0.0, 0.0, 0.0}, {0.3, 0.0}};
  p.goal = Vector2d(0.7, 0.15);
  p.max_curvature = 1.5;
  ASSERT_TRUE(planner.final_approach(p));
  const PlanOutcome out = planner.plan(p);
  ASSERT_TRUE(out.solved) << out.failure;
  EXPECT_TRUE(out.final_approach);
  EXPECT_LT((flat_at(out.section, out.section.end()).z - *p.goal).norm(), 1e-9);
  EXPECT_LE(largest_curvature(out.section), 1.5 * 1.02);
}

}  // namespace
}  // namespace robocoop::behaviours
