// The nonlinear program of one planned section (planning/section_program.hpp): its analytic
// gradients against central finite differences (cost, every inequality row, the equalities) on
// the program's shapes (moving start, start at rest, final approach with and without a goal
// heading, planned step with neighbours and an intuitive section), its row counts against the
// arrays, and its rows' values against their formulas.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "robocoop/behaviours/planning/section_program.hpp"
#include "planning_test_support.hpp"

namespace robocoop::behaviours {
namespace {

using Eigen::Vector2d;
using planning_test::square;

// A spline section through `count` points evenly spread from a to b (a straight, uniform
// section when the points sit at the Greville abscissae; here, near enough).
Section line_section(const Vector2d& a, const Vector2d& b, double start, double duration, const Vector2d& bend = Vector2d::Zero()) {
  Vector2d pts[8];
  for (int i = 0; i < 8; ++i) {
    const double u = i / 7.0;
    pts[i] = a + u * (b - a) + 4.0 * u * (1 - u) * bend;
  }
  return planning_test::spline_section(start, duration, pts);
}

// Everything a program refers to, kept at fixed addresses (the program keeps references).
struct Rig {
  FlatnessPlannerParams params;
  BSplineBasis basis{8, 3};
  SampledBasis samples;
  BasisSample at_start;
  std::vector<Obstacle> obstacles;
  std::vector<PlannedNeighbour> neighbours;
  Section intuitive;
  PlanningProblem problem;

  Rig() : samples(sample_basis(basis, params.samples)), at_start(sample_at(basis, 0.0)) {
    problem.start = 1.0;
    problem.horizon = 2.0;
    problem.update_period = 0.5;
    problem.radius = 0.2;
    problem.limits = {0.5, 1.5, 0.5, 3.0};
    problem.from = {{0.0, 0.0, 0.1}, {0.3, 0.2}};
    problem.goal = Vector2d(5.0, 0.5);
  }
  Rig(const Rig&) = delete;
  Rig& operator=(const Rig&) = delete;

  void use_obstacles() {
    obstacles = {Circle{{1.0, 0.55}, 0.25}, square({1.3, -0.6}, 0.2), Circle{{20.0, 20.0}, 1.0}};
    problem.obstacles = obstacles;
    problem.bounds = {{-1.0, -1.2}, {6.0, 1.2}};
  }
  std::unique_ptr<SectionProgram> program(bool final_approach) {
    return std::make_unique<SectionProgram>(problem, params, basis, samples, at_start, final_approach);
  }
};

// The generic point: the straight initial guess turned 0.3 rad, moved by a fixed irregular offset
// (and a longer duration, for a final section).
std::vector<double> generic_x(const SectionProgram& prog) {
  std::vector<double> x = prog.initial(nullptr, 0.3);
  const int n = prog.variables() - (prog.final_approach() ? 1 : 0);
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] += 0.04 * std::sin(1.7 * i + 0.4);
  if (prog.final_approach()) x.back() += 0.37;
  return x;
}

constexpr double kH = 1e-6;
constexpr double kRel = 1e-4;
constexpr double kAbs = 1e-6;

// |analytic - fd| <= kRel |analytic| + kAbs for every entry; reports the worst entry.
struct Comparison {
  double worst = 0.0;
  std::string where;
  void add(double analytic, double fd, const std::string& label) {
    const double excess = std::abs(analytic - fd) - (kRel * std::abs(analytic) + kAbs);
    if (excess > worst) {
      worst = excess;
      std::ostringstream os;
      os << label << ": analytic " << analytic << " finite difference " << fd;
      where = os.str();
    }
  }
};

void check_cost_gradient(const SectionProgram& prog, const std::vector<double>& x0, const char* what) {
  const int n = prog.variables();
  std::vector<double> grad(static_cast<std::size_t>(n), 0.0);
  const double J = prog.cost(x0.data(), grad.data());
  EXPECT_TRUE(std::isfinite(J));
  EXPECT_EQ(J, prog.cost(x0.data(), nullptr));  // the value does not depend on asking for the gradient
  Comparison cmp;
  double norm = 0.0;
  for (int j = 0; j < n; ++j) {
    std::vector<double> xp = x0, xm = x0;
    xp[static_cast<std::size_t>(j)] += kH;
    xm[static_cast<std::size_t>(j)] -= kH;
    const double fd = (prog.cost(xp.data(), nullptr) - prog.cost(xm.data(), nullptr)) / (2 * kH);
    cmp.add(grad[static_cast<std::size_t>(j)], fd, std::string(what) + " d/dx" + std::to_string(j));
    norm += std::abs(grad[static_cast<std::size_t>(j)]);
  }
  EXPECT_GT(norm, 1e-3) << what;  // a gradient that is all zeros would match nothing
  EXPECT_LE(cmp.worst, 0.0) << cmp.where;
}

// Inequalities or equalities: value and row-major Jacobian through `eval(x, out, jac)`.
template <class Eval>
void check_jacobian(int rows, int n, const std::vector<double>& x0, Eval eval, int per_sample, const char* what) {
  std::vector<double> g(static_cast<std::size_t>(rows)), jac(static_cast<std::size_t>(rows * n));
  eval(x0.data(), g.data(), jac.data());
  std::vector<double> g_only(static_cast<std::size_t>(rows));
  eval(x0.data(), g_only.data(), nullptr);
  for (int r = 0; r < rows; ++r) {
    ASSERT_TRUE(std::isfinite(g[static_cast<std::size_t>(r)])) << what << " row " << r;
    EXPECT_EQ(g[static_cast<std::size_t>(r)], g_only[static_cast<std::size_t>(r)]) << what << " row " << r;
  }
  std::vector<double> gp(static_cast<std::size_t>(rows)), gm(static_cast<std::size_t>(rows));
  Comparison cmp;
  for (int j = 0; j < n; ++j) {
    std::vector<double> xp = x0, xm = x0;
    xp[static_cast<std::size_t>(j)] += kH;
    xm[static_cast<std::size_t>(j)] -= kH;
    eval(xp.data(), gp.data(), nullptr);
    eval(xm.data(), gm.data(), nullptr);
    for (int r = 0; r < rows; ++r) {
      const double fd = (gp[static_cast<std::size_t>(r)] - gm[static_cast<std::size_t>(r)]) / (2 * kH);
      const double a = jac[static_cast<std::size_t>(r * n + j)];
      std::ostringstream label;
      label << what << " row " << r;
      if (per_sample > 0) label << " (sample " << r / per_sample << ", kind " << r % per_sample << ")";
      label << " column " << j;
      cmp.add(a, fd, label.str());
    }
  }
  EXPECT_LE(cmp.worst, 0.0) << cmp.where;
}

void check_all_gradients(Rig& su, const SectionProgram& prog, const std::vector<double>& x) {
  for (PlannerCost c : {PlannerCost::time, PlannerCost::energy, PlannerCost::mixed}) {
    su.problem.cost = c;  // the program reads the problem by reference
    check_cost_gradient(prog, x, c == PlannerCost::time ? "time cost" : c == PlannerCost::energy ? "energy cost" : "mixed cost");
  }
  su.problem.cost = PlannerCost::time;
  const int n = prog.variables();
  check_jacobian(
      prog.inequalities(), n, x, [&](const double* xx, double* out, double* jac) { prog.inequality(xx, out, jac); },
      prog.per_sample(), "inequality");
  check_jacobian(
      prog.equalities(), n, x, [&](const double* xx, double* out, double* jac) { prog.equality(xx, out, jac); }, 0,
      "equality");
}

// The arrays are exactly inequalities() (equalities()) rows of variables() columns: guard
// values around them stay untouched, and every entry inside is written.
void check_array_sizes(const SectionProgram& prog, const std::vector<double>& x) {
  constexpr int G = 64;
  constexpr double kGuard = -12345.678;
  const int n = prog.variables();
  for (int which = 0; which < 2; ++which) {
    const int m = which == 0 ? prog.inequalities() : prog.equalities();
    std::vector<double> out(static_cast<std::size_t>(m + 2 * G), kGuard);
    std::vector<double> jac(static_cast<std::size_t>(m * n + 2 * G), kGuard);
    std::fill(out.begin() + G, out.end() - G, std::nan(""));
    std::fill(jac.begin() + G, jac.end() - G, std::nan(""));
    if (which == 0)
      prog.inequality(x.data(), out.data() + G, jac.data() + G);
    else
      prog.equality(x.data(), out.data() + G, jac.data() + G);
    for (int i = 0; i < G; ++i) {
      EXPECT_EQ(out[static_cast<std::size_t>(i)], kGuard) << which;
      EXPECT_EQ(out[static_cast<std::size_t>(m + G + i)], kGuard) << which << " overflow past row " << m;
      EXPECT_EQ(jac[static_cast<std::size_t>(i)], kGuard) << which;
      EXPECT_EQ(jac[static_cast<std::size_t>(m * n + G + i)], kGuard) << which << " Jacobian overflow";
    }
    for (int i = 0; i < m; ++i) EXPECT_TRUE(std::isfinite(out[static_cast<std::size_t>(G + i)])) << which << " row " << i << " unset";
    for (int i = 0; i < m * n; ++i) EXPECT_TRUE(std::isfinite(jac[static_cast<std::size_t>(G + i)])) << which << " entry " << i << " unset";
  }
  std::vector<double> grad(static_cast<std::size_t>(n + 2 * G), kGuard);
  prog.cost(x.data(), grad.data() + G);
  for (int i = 0; i < G; ++i) {
    EXPECT_EQ(grad[static_cast<std::size_t>(i)], kGuard);
    EXPECT_EQ(grad[static_cast<std::size_t>(n + G + i)], kGuard);
  }
}

// The sizes a program's shape gives it; a count left empty is not checked.
struct Counts {
  std::optional<int> variables{}, per_sample{}, inequalities{}, equalities{};
};

// Whether the turn-rate and acceleration rows (w, v', w') of base sample k are in the
// solver's program: at every third sample (the 3rd, 6th, ...: k = 2, 5, 8, 11 of 14) by
// default (FlatnessPlannerParams::rate_every), at all of them when not thinned.
bool rates_expected(const SectionProgram& prog, std::size_t k) {
  return !prog.thinned_rates() || k % 3 == 2;
}

// The per-sample rows of a program's solver program (screening leaves out rows that cannot
// bind); checks that the speed row is at every sample and the other rate rows where expected.
int kept_rows(const SectionProgram& prog, std::size_t samples) {
  int kept = 0;
  for (std::size_t k = 0; k < samples; ++k) {
    EXPECT_TRUE(prog.kept(k, 0)) << "sample " << k << " speed row";
    for (int r = 1; r < 4; ++r)
      EXPECT_EQ(prog.kept(k, r), rates_expected(prog, k)) << "sample " << k << " rate row " << r;
    for (int r = 0; r < prog.per_sample(); ++r) kept += prog.kept(k, r) ? 1 : 0;
  }
  return kept;
}

// The program's counts, then every analytic gradient and its arrays' sizes at the generic point.
void check_program(Rig& su, const SectionProgram& prog, const Counts& counts) {
  if (counts.variables) {
    EXPECT_EQ(prog.variables(), *counts.variables);
  }
  if (counts.per_sample) {
    EXPECT_EQ(prog.per_sample(), *counts.per_sample);
  }
  if (counts.inequalities) {
    EXPECT_EQ(prog.inequalities(), *counts.inequalities);
  }
  if (counts.equalities) {
    EXPECT_EQ(prog.equalities(), *counts.equalities);
  }
  const auto x = generic_x(prog);
  check_all_gradients(su, prog, x);
  check_array_sizes(prog, x);
}

TEST(SectionProgram, MovingStartWithObstaclesAndWalls) {
  Rig su;
  su.use_obstacles();
  const auto prog = su.program(false);
  // 6 free control points (P0 and P1 fixed by continuity); per sample: v, w, v', w', the two
  // obstacles within reach (not the far one), the walls within reach (left, bottom, top).
  // No extra rows when moving. Where the start is too far from an obstacle or a wall to reach
  // it by a sample's time, its row is screened out.
  const int kept = kept_rows(*prog, 14);
  EXPECT_LT(kept, 9 * 14);
  EXPECT_GT(kept, 14 + 3 * 4);  // some obstacle and wall rows stay
  // Extra rows: the 7 derivative control points. (At 0.3 m/s it cannot stop within T_c, so no
  // heading cone: UnderWayItCannotStopAndGoBackTheWayItCame.)
  check_program(su, *prog, {.variables = 12, .per_sample = 4 + 2 + 3, .inequalities = kept + 7, .equalities = 1});
}

TEST(SectionProgram, StartAtRest) {
  Rig su;
  su.use_obstacles();
  su.problem.from = {{0.0, 0.0, 0.4}, {0.0, 0.0}};
  const auto prog = su.program(false);
  // Extra rows: + forward start, + |z''(0)| <= a_max, + the departure within w_max t of the
  // heading at the 3 samples of [0, T_c] (t = 2/13, 4/13, 6/13 s).
  const int kept = kept_rows(*prog, 14);
  EXPECT_LT(kept, 9 * 14);
  check_program(su, *prog, {.variables = 12, .inequalities = kept + 2 + 3 + 7, .equalities = 1});
}

TEST(SectionProgram, FromRestItSetsOffWithinTheTurnItCanMake) {
  // From rest facing +x: a section that sets off backwards (z''(0) = 0, so the rows at the start
  // hold) breaks the departure rows; one that sets off forward, or turning within w_max t,
  // keeps them.
  Rig su;
  su.problem.from = {{0.0, 0.0, 0.0}, {0.0, 0.0}};
  const auto prog = su.program(false);
  std::vector<double> g(static_cast<std::size_t>(prog->inequalities()));
  // The departure rows come after the sampled rows and the two start rows, before the speed rows.
  const std::size_t first = g.size() - 7 - 3;
  const auto departure = [&](const Vector2d& way, double bend) {
    std::vector<double> x(static_cast<std::size_t>(prog->variables()));
    for (int i = 2; i < 8; ++i) {
      const double u = (i - 2) / 5.0;  // P2 on P0 (z''(0) = 0), then along `way`, bending
      const Vector2d p = u * 0.9 * way + bend * u * u * Vector2d(-way.y(), way.x());
      x[static_cast<std::size_t>(2 * (i - 2))] = p.x();
      x[static_cast<std::size_t>(2 * (i - 2) + 1)] = p.y();
    }
    prog->inequality(x.data(), g.data(), nullptr);
    double worst = -1e9;
    for (std::size_t r = first; r < first + 3; ++r) worst = std::max(worst, g[r]);
    return worst;
  };
  EXPECT_GT(departure({-1.0, 0.0}, 0.0), 0.5);  // backwards
  EXPECT_GT(departure({0.0, 1.0}, 0.0), 0.1);   // sideways
  EXPECT_LE(departure({1.0, 0.0}, 0.0), 0.0);   // forward
  EXPECT_LE(departure({1.0, 0.0}, 0.1), 0.0);   // forward, bending a little
  check_all_gradients(su, *prog, generic_x(*prog));
}

TEST(SectionProgram, UnderWayItCannotStopAndGoBackTheWayItCame) {
  // Moving along +x slowly enough to stop within T_c / 2 (0.1 m/s; a_max T_c / 2 = 0.125 m/s), a section
  // that stops and comes back along the same line turns at no rate (z' x z'' = 0 all along), so
  // only the heading cone sees its flip.
  Rig su;
  su.problem.from = {{0.0, 0.0, 0.0}, {0.1, 0.0}};
  const auto prog = su.program(false);
  ASSERT_EQ(prog->inequalities(), kept_rows(*prog, 14) + 3 + 7);  // + the cone at 3 samples
  su.problem.from = {{0.0, 0.0, 0.0}, {0.3, 0.0}};
  EXPECT_EQ(su.program(false)->inequalities(), kept_rows(*su.program(false), 14) + 7);  // too fast to stop: none
  su.problem.from = {{0.0, 0.0, 0.0}, {0.1, 0.0}};
  const Vector2d p1 = prog->section(prog->initial(nullptr).data()).points[1];
  std::vector<double> x(static_cast<std::size_t>(prog->variables()));
  for (int i = 2; i < 8; ++i) x[static_cast<std::size_t>(2 * (i - 2))] = p1.x() - 0.15 * (i - 1);  // back along -x
  std::vector<double> g(static_cast<std::size_t>(prog->inequalities()));
  prog->inequality(x.data(), g.data(), nullptr);
  double worst = -1e9;
  for (std::size_t r = g.size() - 7 - 3; r < g.size() - 7; ++r) worst = std::max(worst, g[r]);
  EXPECT_GT(worst, 0.1);
}

TEST(SectionProgram, FinalApproachWithFreeDuration) {
  Rig su;
  su.problem.goal = Vector2d(0.6, 0.25);
  su.obstacles = {Circle{{0.3, -0.5}, 0.15}};
  su.problem.obstacles = su.obstacles;
  const auto prog = su.program(true);
  ASSERT_TRUE(prog->final_approach());
  // P0, P1 fixed at the start, the last three on the goal: points 2..4 free, and the duration.
  check_program(su, *prog, {.variables = 3 * 2 + 1, .per_sample = 5, .inequalities = kept_rows(*prog, 14) + 7, .equalities = 1});
}

TEST(SectionProgram, FinalApproachWithGoalHeading) {
  Rig su;
  su.problem.goal = Vector2d(0.6, 0.25);
  su.problem.goal_heading = 0.3;
  const auto prog = su.program(true);
  // + a row keeping the last free point behind the goal, + an equality arriving along the heading.
  check_program(su, *prog,
                {.variables = 7, .inequalities = kept_rows(*prog, 14) + 1 + 7, .equalities = 2});
}

TEST(SectionProgram, FinalApproachFromRestWithGoalHeading) {
  Rig su;
  su.problem.from = {{0.0, 0.0, -0.2}, {0.0, 0.0}};
  su.problem.goal = Vector2d(0.5, -0.3);
  su.problem.goal_heading = -1.0;
  const auto prog = su.program(true);
  // No heading cone for a final section (its times move with its duration).
  check_program(su, *prog, {.inequalities = kept_rows(*prog, 14) + 2 + 1 + 7, .equalities = 2});
}

TEST(SectionProgram, FinalApproachWithANeighbourMovesWithTheDuration) {
  // A neighbour's section is read at t = tau + s T: with a free duration its rows depend on T
  // through the neighbour's motion too.
  Rig su;
  su.problem.goal = Vector2d(0.6, 0.25);
  su.neighbours = {PlannedNeighbour{line_section({1.5, 0.8}, {0.2, 0.9}, 0.8, 2.5, {0.1, 0.2}), 0.2, true, false}};
  su.problem.neighbours = su.neighbours;
  const auto prog = su.program(true);
  check_program(su, *prog, {.per_sample = 5});
}

TEST(SectionProgram, PlannedStepWithNeighboursAndIntuitiveSection) {
  Rig su;
  su.problem.comm_range = 3.0;
  su.neighbours = {
      PlannedNeighbour{line_section({2.5, 0.2}, {1.3, 0.1}, 1.0, 2.0, {0.0, 0.15}), 0.2, true, false},     // head-on
      PlannedNeighbour{line_section({-1.0, 1.5}, {-1.5, 2.1}, 0.5, 2.0, {0.1, 0.0}), 0.25, false, true}};  // stay connected
  su.problem.neighbours = su.neighbours;
  su.intuitive = line_section({0.0, 0.0}, {0.95, 0.12}, 1.0, 2.0, {0.0, 0.05});
  su.problem.intuitive = &su.intuitive;
  const auto prog = su.program(false);
  // Per sample: + separation, + connection. The intuitive section shares the basis, so the
  // deviation is bounded on the 6 free control points, after the speed rows (extra rows), and
  // the rows that cannot bind within that bound are screened out of the solver's program:
  // the separation and connection rows at the samples where the neighbour is more than
  // max_deviation from binding. The rate rows stay (thinned: kept_rows).
  ASSERT_TRUE(prog->screened());
  const int kept = kept_rows(*prog, su.samples.size());
  EXPECT_LT(kept, 14 + 3 * 4 + 2 * 14);
  check_program(su, *prog, {.per_sample = 4 + 1 + 1, .inequalities = kept + 7 + 6});
}

TEST(SectionProgram, ScreenedRowsCannotBindWithinTheDeviationBound) {
  // Wherever the planned section is within max_deviation of the intuitive one, every row left
  // out of the solver's program holds. Checked with the free control points pushed max_deviation from the
  // intuitive ones toward each obstacle and neighbour, and in a spread of other directions.
  Rig su;
  su.use_obstacles();
  // So fast that the reach from the start screens nothing: only the deviation bound does.
  su.problem.limits.v_max = 5.0;
  su.problem.comm_range = 2.5;
  su.neighbours = {
      PlannedNeighbour{line_section({2.6, 0.3}, {1.4, 0.1}, 1.0, 2.0, {0.0, 0.15}), 0.2, true, false},
      PlannedNeighbour{line_section({-1.0, 1.2}, {-1.4, 1.6}, 0.5, 2.0, {0.1, 0.0}), 0.25, false, true}};
  su.problem.neighbours = su.neighbours;
  su.intuitive = line_section({0.0, 0.0}, {0.95, 0.12}, 1.0, 2.0, {0.0, 0.05});
  su.problem.intuitive = &su.intuitive;
  const auto prog = su.program(false);
  ASSERT_TRUE(prog->screened());
  const int per = prog->per_sample();
  const double eps = su.params.max_deviation;
  std::vector<Vector2d> toward;
  for (int k = 0; k < 16; ++k) toward.push_back({std::cos(0.3927 * k), std::sin(0.3927 * k)});
  for (const Vector2d& c : {Vector2d(1.0, 0.55), Vector2d(1.3, -0.6), Vector2d(2.0, 0.2), Vector2d(-1.2, 1.4)})
    for (int i = 2; i < 8; ++i) toward.push_back((c - su.intuitive.points[static_cast<std::size_t>(i)]).normalized());
  int checked = 0;
  std::vector<double> rows(static_cast<std::size_t>(per));
  for (std::size_t d = 0; d < toward.size(); ++d) {
    for (const double share : {1.0, 0.6}) {
      std::vector<double> x(static_cast<std::size_t>(prog->variables()));
      for (int i = 2; i < 8; ++i) {
        // Toward it, each point a little turned another way, so that the shape changes too.
        const double turn = 0.2 * std::sin(1.3 * i + static_cast<double>(d));
        const Vector2d u = Eigen::Rotation2Dd(turn) * toward[d];
        const Vector2d p = su.intuitive.points[static_cast<std::size_t>(i)] + share * eps * u;
        x[static_cast<std::size_t>(2 * (i - 2))] = p.x();
        x[static_cast<std::size_t>(2 * (i - 2) + 1)] = p.y();
      }
      for (std::size_t k = 0; k < su.samples.size(); ++k) {
        prog->rows_at(x.data(), su.samples[k], rows.data());
        for (int r = 4; r < per; ++r) {  // past the rate rows, which are thinned, not screened
          if (prog->kept(k, r)) continue;
          ++checked;
          EXPECT_LE(rows[static_cast<std::size_t>(r)], 0.0) << "sample " << k << " row " << r << " direction " << d;
        }
      }
    }
  }
  EXPECT_GT(checked, 10 * static_cast<int>(toward.size()));  // obstacle, wall and neighbour rows went
  check_all_gradients(su, *prog, generic_x(*prog));
}

// A random section of a moving start's program (8 points, not final) that keeps to the speed
// limit on its derivative's control points: each free point a step from the one before, as long
// as the limit allows (or, one trial in three, a random share of it), toward `aim` on even
// trials, anywhere on odd ones, each step a little turned.
std::vector<double> at_the_speed_limit(const Rig& su, const SectionProgram& prog, const Vector2d& aim, int trial,
                                       std::mt19937_64& rng) {
  // c_i = p / (t_{i+p+1} - t_{i+1}) on the clamped uniform knots of 8 points, degree 3: the
  // derivative's control points are c_i (P_{i+1} - P_i) / T.
  const double c[7] = {15.0, 7.5, 5.0, 5.0, 5.0, 7.5, 15.0};
  const double T = su.problem.horizon, v_max = su.problem.limits.v_max;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vector2d to = trial % 2 == 0 ? aim : Vector2d(4.0 * u(rng) - 2.0, 4.0 * u(rng) - 2.0);
  std::vector<double> x(static_cast<std::size_t>(prog.variables()));
  Vector2d at = prog.section(prog.initial(nullptr).data()).points[1];
  for (int i = 2; i < 8; ++i) {
    Vector2d dir = to - at;
    dir = dir.norm() > 1e-9 ? Vector2d(dir.normalized()) : Vector2d(1.0, 0.0);
    dir = Eigen::Rotation2Dd(0.6 * (u(rng) - 0.5)) * dir;
    at += (1.0 - 1e-9) * (trial % 3 == 0 ? u(rng) : 1.0) * v_max * T / c[i - 1] * dir;
    x[static_cast<std::size_t>(2 * (i - 2))] = at.x();
    x[static_cast<std::size_t>(2 * (i - 2) + 1)] = at.y();
  }
  return x;
}

TEST(SectionProgram, ScreenedRowsCannotBindWithinReachOfTheStart) {
  // Wherever the section keeps to the speed limit (the rows on the derivative's control
  // points), it is within v_max t of the start at time t, and every row left out of the
  // solver's program for that reason holds. Checked on random sections at the limit: each
  // free point a step from the one before, as long as the limit allows, toward an obstacle,
  // a wall, a neighbour or anywhere.
  Rig su;
  su.use_obstacles();
  su.problem.comm_range = 2.0;
  su.neighbours = {
      PlannedNeighbour{line_section({2.4, 0.2}, {1.2, 0.1}, 1.0, 2.0, {0.0, 0.15}), 0.2, true, false},
      PlannedNeighbour{line_section({-0.8, 0.8}, {-1.4, 1.1}, 0.5, 2.0, {0.1, 0.0}), 0.25, false, true}};
  su.problem.neighbours = su.neighbours;
  const auto prog = su.program(false);
  ASSERT_FALSE(prog->screened());  // no deviation bound here
  const int per = prog->per_sample();
  const Vector2d targets[] = {{1.0, 0.55}, {1.3, -0.6}, {-1.0, 0.0}, {0.0, -1.2}, {0.0, 1.2}, {1.8, 0.15}, {-1.1, 0.9}};
  std::mt19937_64 rng(5);
  int checked = 0;
  std::vector<double> rows(static_cast<std::size_t>(per));
  std::vector<double> g(static_cast<std::size_t>(prog->inequalities()));
  for (int trial = 0; trial < 400; ++trial) {
    const std::vector<double> x = at_the_speed_limit(su, *prog, targets[trial % std::size(targets)], trial, rng);
    // The section keeps to the limit on the derivative's control points: the last 7 rows.
    prog->inequality(x.data(), g.data(), nullptr);
    for (std::size_t r = g.size() - 7; r < g.size(); ++r) ASSERT_LE(g[r], 1e-9) << "trial " << trial << " speed row " << r;
    for (std::size_t k = 0; k < su.samples.size(); ++k) {
      prog->rows_at(x.data(), su.samples[k], rows.data());
      for (int r = 4; r < per; ++r) {  // past the rate rows, which are thinned, not screened
        if (prog->kept(k, r)) continue;
        ++checked;
        EXPECT_LE(rows[static_cast<std::size_t>(r)], 0.0) << "sample " << k << " row " << r << " trial " << trial;
      }
    }
  }
  EXPECT_GT(checked, 400 * 10);  // obstacle, wall and neighbour rows went
}

TEST(SectionProgram, DeviationOnTheControlPointsBoundsItEverywhere) {
  // |P_i - Q_i|^2 / eps^2 - 1 per free point; where every row holds, the planned section is
  // within max_deviation of the intuitive one at every time (convex hull), checked densely.
  Rig su;
  su.intuitive = line_section({0.0, 0.0}, {0.95, 0.12}, 1.0, 2.0, {0.0, 0.05});
  su.problem.intuitive = &su.intuitive;
  const auto prog = su.program(false);
  ASSERT_EQ(prog->per_sample(), 4);
  const auto x = generic_x(*prog);
  std::vector<double> g(static_cast<std::size_t>(prog->inequalities()));
  prog->inequality(x.data(), g.data(), nullptr);
  const Section planned = prog->section(x.data());
  const double eps = su.params.max_deviation;
  const double* rows = g.data() + g.size() - 6;
  for (int i = 2; i < 8; ++i) {
    const double d = (planned.points[static_cast<std::size_t>(i)] -
                      su.intuitive.points[static_cast<std::size_t>(i)])
                         .norm();
    EXPECT_NEAR(rows[i - 2], d * d / (eps * eps) - 1.0, 1e-12) << i;
  }
  // Where every row holds, the bound holds between the samples too.
  std::vector<double> y = x;
  const std::vector<double> q = [&] {
    std::vector<double> v(x.size());
    for (int i = 2; i < 8; ++i) {
      v[static_cast<std::size_t>(2 * (i - 2))] =
          su.intuitive.points[static_cast<std::size_t>(i)].x();
      v[static_cast<std::size_t>(2 * (i - 2) + 1)] =
          su.intuitive.points[static_cast<std::size_t>(i)].y();
    }
    return v;
  }();
  const auto worst_at = [&](double share) {
    for (std::size_t k = 0; k < y.size(); ++k) y[k] = q[k] + share * (x[k] - q[k]);
    prog->inequality(y.data(), g.data(), nullptr);
    return *std::max_element(g.end() - 6, g.end());
  };
  // Moved away from (or toward) the intuitive section until it is on the bound.
  double lo = 0.0, hi = 1.0;
  while (worst_at(hi) <= 0.0) hi *= 2.0;
  for (int k = 0; k < 40; ++k) (worst_at(0.5 * (lo + hi)) <= 0.0 ? lo : hi) = 0.5 * (lo + hi);
  const double worst_row = worst_at(lo);
  ASSERT_LE(worst_row, 0.0);
  EXPECT_GT(worst_row, -1e-6);  // on the bound, so that the check below means something
  const Section near = prog->section(y.data());
  for (int k = 0; k <= 400; ++k) {
    const double t = 1.0 + 2.0 * k / 400.0;
    EXPECT_LE((flat_at(near, t).z - flat_at(su.intuitive, t).z).norm(), eps + 1e-12) << t;
  }
  check_all_gradients(su, *prog, x);
}

TEST(SectionProgram, DeviationFromASectionOfAnotherShapeIsSampled) {
  // An intuitive section that does not share the planned one's basis (another duration, or a
  // braking arc) is compared at the samples: one row per sample.
  Rig su;
  su.intuitive = line_section({0.0, 0.0}, {0.95, 0.12}, 1.0, 2.5, {0.0, 0.05});
  su.problem.intuitive = &su.intuitive;
  check_program(su, *su.program(false), {.per_sample = 4 + 1, .inequalities = 14 + 3 * 4 + 14 + 7});
  su.intuitive = braking_section(Reference{{0.0, 0.0, 0.1}, {0.3, 0.2}}, 1.0, 0.5, 2.0);
  check_program(su, *su.program(false), {.per_sample = 4 + 1, .inequalities = 14 + 3 * 4 + 14 + 7});
}

TEST(SectionProgram, AddedSamplesAddRows) {
  Rig su;
  su.use_obstacles();
  const auto prog = su.program(false);
  const int before = prog->inequalities();
  const SampledBasis more{sample_at(su.basis, 0.33), sample_at(su.basis, 0.71)};
  prog->add_samples(more);
  int added = 0, ahead = 0;  // the rows of the added samples; the rows before the second one's
  for (std::size_t k = 0; k < 16; ++k)
    for (int r = 0; r < prog->per_sample(); ++r) {
      added += k >= 14 && prog->kept(k, r) ? 1 : 0;
      ahead += k < 15 && prog->kept(k, r) ? 1 : 0;
    }
  EXPECT_GE(added, 2 * 4);  // the rate rows at least
  EXPECT_EQ(prog->inequalities(), before + added);
  const auto x = generic_x(*prog);
  // The added samples' rows come after the base samples', before the extra rows.
  std::vector<double> g(static_cast<std::size_t>(prog->inequalities()));
  prog->inequality(x.data(), g.data(), nullptr);
  const Section s = prog->section(x.data());
  const double V = 0.97 * 0.5;
  const FlatOutput f = flat_at(s, 1.0 + 0.71 * 2.0);
  EXPECT_NEAR(g[static_cast<std::size_t>(ahead)], (f.dz.squaredNorm() - V * V) / (V * V), 1e-12);
  check_array_sizes(*prog, x);
  check_jacobian(
      prog->inequalities(), prog->variables(), x,
      [&](const double* xx, double* out, double* jac) { prog->inequality(xx, out, jac); }, prog->per_sample(), "inequality");
}

TEST(SectionProgram, TurnRateAndAccelerationRowsAreThinnedToEveryThirdSample) {
  // The speed row at every sample; w, v', w' at the 3rd, 6th, 9th and 12th of 14 only; samples
  // added where a limit broke bring all four (whatever their index). The solver's rows are the
  // kept ones, in order, with their values; the dense check still judges the thinned ones.
  // rate_every 1 keeps them all; a car keeps them all.
  Rig su;
  su.use_obstacles();
  const auto prog = su.program(false);
  ASSERT_TRUE(prog->thinned_rates());
  for (std::size_t k = 0; k < 14; ++k) {
    EXPECT_TRUE(prog->kept(k, 0)) << k;
    const bool rates = k == 2 || k == 5 || k == 8 || k == 11;
    for (int r = 1; r < 4; ++r)
      EXPECT_EQ(prog->kept(k, r), rates) << "sample " << k << " row " << r;
  }
  const int before = prog->inequalities();
  const SampledBasis more{sample_at(su.basis, 0.33), sample_at(su.basis, 0.71)};  // samples 14, 15
  prog->add_samples(more);
  for (std::size_t k = 14; k < 16; ++k)
    for (int r = 0; r < 4; ++r)
      EXPECT_TRUE(prog->kept(k, r)) << "added sample " << k << " row " << r;
  int added = 0;
  for (std::size_t k = 14; k < 16; ++k)
    for (int r = 0; r < prog->per_sample(); ++r) added += prog->kept(k, r) ? 1 : 0;
  EXPECT_EQ(prog->inequalities(), before + added);

  // The packed rows are rows_at's kept slots (with the sample margin), sample by sample.
  const auto x = generic_x(*prog);
  std::vector<double> g(static_cast<std::size_t>(prog->inequalities()));
  prog->inequality(x.data(), g.data(), nullptr);
  const int per = prog->per_sample();
  std::vector<double> rows(static_cast<std::size_t>(per));
  std::size_t at = 0;
  for (std::size_t k = 0; k < 16; ++k) {
    prog->rows_at(x.data(), k < 14 ? su.samples[k] : more[k - 14], rows.data(), true);
    for (int r = 0; r < per; ++r) {
      if (prog->kept(k, r)) {
        EXPECT_EQ(g[at++], rows[static_cast<std::size_t>(r)]) << "sample " << k << " row " << r;
      }
    }
  }
  EXPECT_EQ(static_cast<int>(at) + 7,
            prog->inequalities());  // then the 7 speed rows on the control points

  // A section turning faster than w_max: the thinned samples' violations count in the dense check.
  std::vector<double> fast(x.size());
  for (int i = 2; i < 8; ++i) {
    const double a = 0.9 * (i - 1);  // a tight curve: about 0.9 rad per control point
    fast[static_cast<std::size_t>(2 * (i - 2))] = 0.3 * std::sin(a);
    fast[static_cast<std::size_t>(2 * (i - 2) + 1)] = 0.3 * (1.0 - std::cos(a));
  }
  const std::vector<double> v = prog->violation_at(fast.data(), su.samples);
  bool thinned_broken = false;
  for (std::size_t k = 0; k < 14; ++k) {
    prog->rows_at(fast.data(), su.samples[k], rows.data());
    double worst = 0.0;
    for (double r : rows) worst = std::max(worst, r);
    EXPECT_EQ(v[k], worst) << "sample " << k;
    thinned_broken =
        thinned_broken || (!prog->kept(k, 1) && std::max({rows[1], rows[2], rows[3]}) > 0.0);
  }
  EXPECT_TRUE(thinned_broken);  // the case is one where a thinned row is broken

  su.params.rate_every = 1;
  const auto every = su.program(false);
  EXPECT_FALSE(every->thinned_rates());
  for (std::size_t k = 0; k < 14; ++k)
    for (int r = 0; r < 4; ++r)
      EXPECT_TRUE(every->kept(k, r)) << "rate_every 1, sample " << k << " row " << r;
  su.params.rate_every = 3;
  su.problem.max_curvature = 1.0;
  const auto car = su.program(false);
  EXPECT_FALSE(car->thinned_rates());
  for (std::size_t k = 0; k < 14; ++k)
    for (int r = 0; r < 4; ++r) EXPECT_TRUE(car->kept(k, r)) << "car sample " << k << " row " << r;
}

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

TEST(SectionProgram, RowsMatchTheirFormulas) {
  // Each per-sample row, from the section's flat output at t = tau + s T: v, w, v', w' (their
  // signs say whether the tightened limit holds), the clearances in metres, the walls.
  Rig su;
  su.use_obstacles();
  const auto prog = su.program(false);
  const auto x = generic_x(*prog);
  const Section sec = prog->section(x.data());
  const int per = prog->per_sample();
  std::vector<double> g(static_cast<std::size_t>(per));
  const double R = 0.2 + 0.1;
  for (std::size_t k = 0; k < su.samples.size(); ++k) {
    // Every row, screened out of the solver's program or not, with the samples' margin.
    prog->rows_at(x.data(), su.samples[k], g.data(), true);
    const double s = su.samples[k].s;
    const double tight = s > 0.0 ? 0.97 : 1.0;
    const double V = tight * 0.5, W = tight * 1.5, A = tight * 0.5, D = tight * 3.0;
    const FlatOutput f = flat_at(sec, 1.0 + s * 2.0);
    const UnicycleState u = unicycle_from_flat(f, 0.0);
    const double* row = g.data();
    const double m = f.dz.squaredNorm(), q = cross(f.dz, f.ddz), G = m + 1e-4 * V * V;
    EXPECT_NEAR(row[0], (m - V * V) / (V * V), 1e-9) << k;
    EXPECT_NEAR(row[1], (std::abs(q) - W * m) / (W * G), 1e-9) << k;
    EXPECT_NEAR(row[2], (std::abs(f.dz.dot(f.ddz)) - A * std::sqrt(m)) / (A * std::sqrt(G)), 1e-9) << k;
    // Each rate row's sign is that of |rate| - limit.
    EXPECT_EQ(row[1] > 0.0, std::abs(u.twist.w) > W) << k;
    EXPECT_EQ(row[2] > 0.0, std::abs(u.dv) > A) << k;
    EXPECT_EQ(row[3] > 0.0, std::abs(u.dw) > D) << k;
    EXPECT_NEAR(row[4], R - signed_distance(f.z, su.obstacles[0]), 1e-12) << k;
    EXPECT_NEAR(row[5], R - signed_distance(f.z, su.obstacles[1]), 1e-12) << k;
    EXPECT_NEAR(row[6], -1.0 + R - f.z.x(), 1e-12) << k;  // left wall
    EXPECT_NEAR(row[7], -1.2 + R - f.z.y(), 1e-12) << k;  // bottom
    EXPECT_NEAR(row[8], f.z.y() - (1.2 - R), 1e-12) << k; // top
  }
  // The continuity equality: (z'(0) x z''(0) - w0 |z'(0)|^2) / (v_max^2 w_max).
  const FlatOutput f0 = flat_at(sec, 1.0);
  double h[1];
  prog->equality(x.data(), h, nullptr);
  EXPECT_NEAR(h[0], (cross(f0.dz, f0.ddz) - 0.2 * f0.dz.squaredNorm()) / (0.25 * 1.5), 1e-12);
}

TEST(SectionProgram, CostMatchesItsFormulas) {
  // time:   |P_last - aim|^2 / (v_max T_p)^2 + smoothness/K sum |z''|^2 / a_max^2, the aim
  //         lookahead T_p v_max = 1.5 m along the goal line;
  // energy: 0.2 progress + smoothness + 1/K sum (|z'|^2 / v_max^2 + c q^2 / (|z'|^2 + eps)^2 / w_max^2);
  // mixed:  (1 - mix) progress + mix energy + smoothness.
  Rig su;
  const auto prog = su.program(false);
  const auto x = generic_x(*prog);
  const Section sec = prog->section(x.data());
  const Vector2d aim = 1.5 * Vector2d(5.0, 0.5).normalized();
  const double progress = (sec.points[7] - aim).squaredNorm() / 1.0;
  double smooth = 0.0, energy = 0.0;
  const double K = 14.0, eps = 0.025 * 0.025;
  for (const BasisSample& b : su.samples) {
    const FlatOutput f = flat_at(sec, 1.0 + b.s * 2.0);
    smooth += 5e-3 / K * f.ddz.squaredNorm() / 0.25;
    const double m = f.dz.squaredNorm(), q = cross(f.dz, f.ddz);
    energy += 1.0 / K * (m / 0.25 + 0.1 / 2.25 * q * q / ((m + eps) * (m + eps)));
  }
  su.problem.cost = PlannerCost::time;
  EXPECT_NEAR(prog->cost(x.data(), nullptr), progress + smooth, 1e-12);
  su.problem.cost = PlannerCost::energy;
  EXPECT_NEAR(prog->cost(x.data(), nullptr), 0.2 * progress + smooth + energy, 1e-12);
  su.problem.cost = PlannerCost::mixed;
  EXPECT_NEAR(prog->cost(x.data(), nullptr), 0.5 * progress + smooth + 0.5 * energy, 1e-12);
}

TEST(SectionProgram, InitialGuessesKeepContinuity) {
  // P0 and P1 carry the start state: position, heading and speed at tau, whatever the guess.
  Rig su;
  for (bool final : {false, true}) {
    if (final) su.problem.goal = Vector2d(0.6, 0.25);
    const auto prog = su.program(final);
    for (double turn : {0.0, -0.6, 1.2}) {
      const auto x = prog->initial(nullptr, turn);
      const Section s = prog->section(x.data());
      EXPECT_EQ(s.start, 1.0);
      const Reference r = reference_at(s, 1.0);
      EXPECT_NEAR(r.pose.x, 0.0, 1e-12);
      EXPECT_NEAR(r.pose.y, 0.0, 1e-12);
      EXPECT_NEAR(r.pose.theta, 0.1, 1e-12);
      EXPECT_NEAR(r.twist.v, 0.3, 1e-12);
      if (final) {
        // It ends on the goal, at rest (z' = z'' = 0 there).
        const FlatOutput e = flat_at(s, s.end());
        EXPECT_LT((e.z - Vector2d(0.6, 0.25)).norm(), 1e-12);
        EXPECT_LT(e.dz.norm(), 1e-12);
        EXPECT_LT(e.ddz.norm(), 1e-12);
        EXPECT_TRUE(s.rests_at_end);
        EXPECT_GE(s.duration, prog->lower_bounds().back());
        EXPECT_LE(s.duration, prog->upper_bounds().back());
      } else {
        EXPECT_EQ(s.duration, 2.0);
      }
    }
  }
}

// The planner's last start when the straight ones fail (docs/planning.md): along the start's
// own arc, its curvature w / v kept, slowing evenly to rest within the horizon. It keeps the
// start state, its points lie on that arc, and it goes no faster than the start nor brakes
// harder than a_max.
TEST(SectionProgram, TheGuessAlongTheArcSlowsOnTheStartsCurvature) {
  Rig su;
  const auto prog = su.program(false);
  const auto x = prog->initial_along_the_arc();
  const Section s = prog->section(x.data());
  const Reference r = reference_at(s, 1.0);
  EXPECT_NEAR(r.pose.x, 0.0, 1e-12);
  EXPECT_NEAR(r.pose.y, 0.0, 1e-12);
  EXPECT_NEAR(r.pose.theta, 0.1, 1e-12);
  EXPECT_NEAR(r.twist.v, 0.3, 1e-12);
  // The circle of radius v / w = 1.5 m tangent to the heading at P1 (P0, P1 carry the state).
  const double R = 0.3 / 0.2;
  const Vector2d centre = s.points[1] + R * Vector2d(-std::sin(0.1), std::cos(0.1));
  for (int i = 2; i < 8; ++i) EXPECT_NEAR((s.points[static_cast<std::size_t>(i)] - centre).norm(), R, 1e-9) << i;
  double way = 0.0;
  Vector2d last = flat_at(s, 1.0).z;
  for (int k = 1; k <= 200; ++k) {
    const double t = 1.0 + 2.0 * k / 200.0;
    const FlatOutput f = flat_at(s, t);
    way += (f.z - last).norm();
    last = f.z;
    EXPECT_LE(f.dz.norm(), 0.3 + 1e-9) << t;
    EXPECT_LE(std::abs(f.dz.normalized().dot(f.ddz)), 0.5) << t;
  }
  EXPECT_LE(way, 0.5 * 0.3 * 2.0 + 0.05);  // slowing evenly to rest: v0 T / 2
  EXPECT_GT(way, 0.2);
}

TEST(SectionProgram, FinalDurationBounds) {
  // lower max(T_c / 2, distance / v_max), upper max(4 T_p, 6 distance / v_max); control points free.
  Rig su;
  su.problem.goal = Vector2d(0.6, 0.8);  // 1 m
  const auto prog = su.program(true);
  const auto lb = prog->lower_bounds(), ub = prog->upper_bounds();
  ASSERT_EQ(static_cast<int>(lb.size()), prog->variables());
  EXPECT_NEAR(lb.back(), 2.0, 1e-12);
  EXPECT_NEAR(ub.back(), 12.0, 1e-12);
  // The control points: within the reach the speed limit allows from the start over the
  // longest duration, 1.05 v_max T_max (at most) on either side.
  for (std::size_t i = 0; i + 1 < lb.size(); ++i) {
    const double start = 0.0;  // the start is at the origin, both axes
    EXPECT_LT(lb[i], start);
    EXPECT_GT(ub[i], start);
    EXPECT_GE(lb[i], start - 1.05 * 0.5 * 12.0 - 1e-9);
    EXPECT_LE(ub[i], start + 1.05 * 0.5 * 12.0 + 1e-9);
  }
  su.problem.goal = Vector2d(0.1, 0.0);  // close: T_c / 2 and 4 T_p
  const auto near = su.program(true);
  EXPECT_NEAR(near->lower_bounds().back(), 0.25, 1e-12);
  EXPECT_NEAR(near->upper_bounds().back(), 8.0, 1e-12);
}

TEST(SectionProgram, BoundsHoldEverySectionWithinTheLimits) {
  // The bounds on the control points are implied by the speed rows (and, planned about an
  // intuitive section, by the deviation rows): every section that keeps to them is within the
  // bounds, so the bounds change nothing but how far SLSQP's steps go.
  Rig su;
  const auto prog = su.program(false);
  const auto lb = prog->lower_bounds(), ub = prog->upper_bounds();
  std::mt19937_64 rng(9);
  double width = 0.0;
  for (std::size_t i = 0; i < lb.size(); ++i) width = std::max(width, ub[i] - lb[i]);
  EXPECT_LT(width, 2.0 * 1.05 * 0.5 * 2.0);  // no wider than the reach over the horizon, both ways
  for (int trial = 0; trial < 200; ++trial) {
    const std::vector<double> x = at_the_speed_limit(su, *prog, Vector2d(std::cos(trial), std::sin(trial)), trial, rng);
    for (std::size_t i = 0; i < x.size(); ++i) {
      EXPECT_GE(x[i], lb[i]) << "trial " << trial << " variable " << i;
      EXPECT_LE(x[i], ub[i]) << "trial " << trial << " variable " << i;
    }
  }
  // About an intuitive section: also within max_deviation of its points (1.05 of it: the
  // tolerance), so the bounds are the two boxes' intersection, which holds every point within
  // max_deviation of the intuitive ones that the reach allows.
  su.intuitive = prog->section(prog->initial(nullptr, 0.2).data());  // from this start, within its reach
  su.problem.intuitive = &su.intuitive;
  const auto planned = su.program(false);
  ASSERT_TRUE(planned->screened());
  const auto plo = planned->lower_bounds(), phi = planned->upper_bounds();
  const double eps = su.params.max_deviation;
  for (int i = 2; i < 8; ++i) {
    for (int a = 0; a < 2; ++a) {
      const std::size_t v = static_cast<std::size_t>(2 * (i - 2) + a);
      const double q = su.intuitive.points[static_cast<std::size_t>(i)][a];
      EXPECT_NEAR(plo[v], std::max(lb[v], q - 1.05 * eps), 1e-12) << i;
      EXPECT_NEAR(phi[v], std::min(ub[v], q + 1.05 * eps), 1e-12) << i;
      EXPECT_LE(plo[v], std::max(lb[v], q - eps)) << i;
      EXPECT_GE(phi[v], std::min(ub[v], q + eps)) << i;
      EXPECT_LT(plo[v], phi[v]) << i;
    }
  }
}

TEST(SectionProgram, WorstViolationCoversEveryKindOfRow) {
  // worst_violation is the max of the per-sample rows (at the given sampling, true limits),
  // the extra rows and |h|.
  Rig su;
  su.use_obstacles();
  const auto prog = su.program(false);
  const auto x = generic_x(*prog);
  const std::vector<double> at = prog->violation_at(x.data(), su.samples);
  ASSERT_EQ(at.size(), su.samples.size());
  double worst = 0.0;
  for (double v : at) {
    EXPECT_GE(v, 0.0);
    worst = std::max(worst, v);
  }
  double h[1];
  prog->equality(x.data(), h, nullptr);
  EXPECT_NEAR(prog->worst_violation(x.data(), su.samples), std::max(worst, std::abs(h[0])), 1e-15);
}

// --- a car-like robot's curvature bound ---------------------------------------------------------

constexpr double kKappa = 1.8;  // 1/m: tan(steer_max) / wheelbase

TEST(SectionProgram, CurvatureRowsMovingStart) {
  // Two rows per sample after the rate rows (+-curvature), and nothing else changes.
  Rig su;
  su.use_obstacles();
  su.problem.max_curvature = kKappa;
  const auto prog = su.program(false);
  check_program(
      su, *prog,
      {.variables = 12, .per_sample = 4 + 2 + 2 + 3, .inequalities = kept_rows(*prog, 14) + 7, .equalities = 1});
}

TEST(SectionProgram, CurvatureFromRestAddsTheStraightStart) {
  // From rest: + h x z'''(0) = 0, the equality that keeps the curvature bounded as the car
  // sets off.
  Rig su;
  su.use_obstacles();
  su.problem.from = {{0.0, 0.0, 0.4}, {0.0, 0.0}};
  su.problem.max_curvature = kKappa;
  const auto prog = su.program(false);
  check_program(su, *prog, {.variables = 12, .inequalities = kept_rows(*prog, 14) + 2 + 7, .equalities = 2});
}

TEST(SectionProgram, CurvatureInAFinalApproachFromRestWithGoalHeading) {
  // Every equality at once (continuity, goal heading, straight start), with a free duration.
  Rig su;
  su.problem.from = {{0.0, 0.0, -0.2}, {0.0, 0.0}};
  su.problem.goal = Vector2d(0.5, -0.3);
  su.problem.goal_heading = -1.0;
  su.problem.max_curvature = kKappa;
  const auto prog = su.program(true);
  check_program(su, *prog, {.per_sample = 6, .inequalities = kept_rows(*prog, 14) + 2 + 1 + 7, .equalities = 3});
}

TEST(SectionProgram, CurvatureInAFinalApproachWhileMoving) {
  Rig su;
  su.problem.goal = Vector2d(0.6, 0.25);
  su.problem.max_curvature = kKappa;
  const auto prog = su.program(true);
  check_program(su, *prog, {.variables = 7, .per_sample = 6, .equalities = 1});
}

TEST(SectionProgram, CurvatureRowsMatchTheirFormula) {
  // (+-q - K m^(3/2)) / (K G^(3/2)) with K tightened like the rate limits (the true bound at
  // the start), each of the sign of +-curvature - K.
  Rig su;
  su.problem.max_curvature = kKappa;
  const auto prog = su.program(false);
  const auto x = generic_x(*prog);
  const Section sec = prog->section(x.data());
  std::vector<double> g(static_cast<std::size_t>(prog->inequalities()));
  const int per = prog->per_sample();
  int broken = 0;
  for (const double bound : {kKappa, 0.05}) {
    su.problem.max_curvature = bound;  // the program reads the problem by reference
    prog->inequality(x.data(), g.data(), nullptr);
    for (std::size_t k = 0; k < su.samples.size(); ++k) {
      const double s = su.samples[k].s;
      const double tight = s > 0.0 ? 0.97 : 1.0;
      const double V = tight * 0.5, K = tight * bound;
      const FlatOutput f = flat_at(sec, 1.0 + s * 2.0);
      const double m = f.dz.squaredNorm(), q = cross(f.dz, f.ddz), G = m + 1e-4 * V * V;
      const double* row = g.data() + k * static_cast<std::size_t>(per);
      EXPECT_NEAR(row[4], (q - K * std::pow(m, 1.5)) / (K * std::pow(G, 1.5)), 1e-9) << k;
      EXPECT_NEAR(row[5], (-q - K * std::pow(m, 1.5)) / (K * std::pow(G, 1.5)), 1e-9) << k;
      const double kappa = car_like_from_flat(f, 1.0, 0.0).curvature;
      EXPECT_EQ(row[4] > 0.0, kappa > K) << k;
      EXPECT_EQ(row[5] > 0.0, -kappa > K) << k;
      broken += std::max(row[4], row[5]) > 0.0 ? 1 : 0;
    }
  }
  // The generic point bends: under the tight bound the rows are tested on both sides of it.
  EXPECT_GT(broken, 0);
}

TEST(SectionProgram, WithoutACurvatureBoundAUnicycleHasNoCurvatureRows) {
  Rig su;
  const auto prog = su.program(false);
  EXPECT_EQ(prog->per_sample(), 4);
  EXPECT_EQ(prog->equalities(), 1);
  su.problem.from = {{0.0, 0.0, 0.4}, {0.0, 0.0}};
  EXPECT_EQ(su.program(false)->equalities(), 1);  // from rest too: no straight start
}

}  // namespace
}  // namespace robocoop::behaviours
