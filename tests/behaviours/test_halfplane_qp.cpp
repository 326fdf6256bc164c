// The 2-variable programme of the safety filter: exact cases, and random programmes against a
// brute-force solution (every candidate vertex and projection, the nearest feasible one).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/LU>

#include "robocoop/behaviours/safety/halfplane_qp.hpp"

namespace robocoop::behaviours {
namespace {

using Eigen::Vector2d;

TEST(HalfPlaneQp, WithoutRowsTheTargetItself) {
  const auto u = closest_in_halfplanes({0.3, -0.2}, {});
  ASSERT_TRUE(u);
  EXPECT_EQ(*u, Vector2d(0.3, -0.2));
}

TEST(HalfPlaneQp, ATargetThatSatisfiesEveryRowStays) {
  const std::vector<HalfPlane> rows = {{{1, 0}, -1.0}, {{0, 1}, -1.0}};
  EXPECT_EQ(*closest_in_halfplanes({0.5, 0.5}, rows), Vector2d(0.5, 0.5));
}

TEST(HalfPlaneQp, ProjectsOntoTheOneRowItBreaks) {
  // x <= 0.5, written -x >= -0.5, with a row that is not a unit vector.
  const std::vector<HalfPlane> rows = {{{-2, 0}, -1.0}};
  const Vector2d u = *closest_in_halfplanes({1.0, 0.3}, rows);
  EXPECT_NEAR(u.x(), 0.5, 1e-12);
  EXPECT_NEAR(u.y(), 0.3, 1e-12);
}

TEST(HalfPlaneQp, ComesToTheCornerOfTwoRows) {
  // x <= 0 and y <= 0 from (1, 1): the corner.
  const std::vector<HalfPlane> rows = {{{-1, 0}, 0.0}, {{0, -1}, 0.0}};
  const Vector2d u = *closest_in_halfplanes({1.0, 1.0}, rows);
  EXPECT_NEAR(u.x(), 0.0, 1e-12);
  EXPECT_NEAR(u.y(), 0.0, 1e-12);
}

TEST(HalfPlaneQp, ALaterRowMovesThePointAlongAnEarlierOne) {
  // y >= 1 first (the point goes up to it), then x + y <= 1.5: on y = 1 the nearest point of
  // the second row is x = 0.5, and projecting onto the second row alone would break the first.
  const std::vector<HalfPlane> rows = {{{0, 1}, 1.0}, {{-1, -1}, -1.5}};
  const Vector2d u = *closest_in_halfplanes({2.0, 0.0}, rows);
  EXPECT_NEAR(u.x(), 0.5, 1e-12);
  EXPECT_NEAR(u.y(), 1.0, 1e-12);
}

TEST(HalfPlaneQp, RowsWithNoCommonPointHaveNoSolution) {
  const std::vector<HalfPlane> rows = {{{1, 0}, 1.0}, {{-1, 0}, 0.0}};  // x >= 1, x <= 0
  EXPECT_FALSE(closest_in_halfplanes({0.0, 0.0}, rows));
  // A zero row holds when b <= 0 and fails otherwise.
  EXPECT_TRUE(closest_in_halfplanes({0.0, 0.0}, std::vector<HalfPlane>{{{0, 0}, -1.0}}));
  EXPECT_FALSE(closest_in_halfplanes({0.0, 0.0}, std::vector<HalfPlane>{{{0, 0}, 1.0}}));
}

TEST(HalfPlaneQp, NotANumberHasNoSolution) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(closest_in_halfplanes({nan, 0.0}, {}));
  EXPECT_FALSE(closest_in_halfplanes({0.0, 0.0}, std::vector<HalfPlane>{{{1, 0}, nan}}));
}

// The nearest feasible point among the projections onto each line and the lines' pairwise
// intersections: the optimum of a feasible programme is one of them.
std::optional<Vector2d> brute_force(const Vector2d& target, const std::vector<HalfPlane>& rows) {
  const auto feasible = [&](const Vector2d& u) {
    for (const HalfPlane& h : rows)
      if (h.a.dot(u) < h.b - 1e-7 * h.a.norm()) return false;
    return true;
  };
  std::vector<Vector2d> candidates{target};
  for (const HalfPlane& h : rows)
    candidates.push_back(target + (h.b - h.a.dot(target)) / h.a.squaredNorm() * h.a);
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t j = i + 1; j < rows.size(); ++j) {
      Eigen::Matrix2d m;
      m.row(0) = rows[i].a.transpose();
      m.row(1) = rows[j].a.transpose();
      if (std::abs(m.determinant()) < 1e-12) continue;
      candidates.push_back(m.inverse() * Vector2d(rows[i].b, rows[j].b));
    }
  std::optional<Vector2d> best;
  for (const Vector2d& c : candidates)
    if (feasible(c) && (!best || (c - target).norm() < (*best - target).norm())) best = c;
  return best;
}

TEST(HalfPlaneQp, AgreesWithBruteForceOnRandomProgrammes) {
  std::mt19937 gen(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int feasible = 0, infeasible = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    std::vector<HalfPlane> rows;
    const int m = 1 + trial % 12;
    for (int k = 0; k < m; ++k) rows.push_back({{unit(gen), unit(gen)}, 0.8 * unit(gen)});
    const Vector2d target(2.0 * unit(gen), 2.0 * unit(gen));
    const auto fast = closest_in_halfplanes(target, rows);
    const auto slow = brute_force(target, rows);
    ASSERT_EQ(fast.has_value(), slow.has_value()) << "trial " << trial;
    if (!fast) {
      ++infeasible;
      continue;
    }
    ++feasible;
    for (const HalfPlane& h : rows) EXPECT_GE(h.a.dot(*fast), h.b - 1e-7 * h.a.norm());
    EXPECT_NEAR((*fast - target).norm(), (*slow - target).norm(), 1e-7) << "trial " << trial;
  }
  // Both kinds were exercised.
  EXPECT_GT(feasible, 1000);
  EXPECT_GT(infeasible, 100);
}

}  // namespace
}  // namespace robocoop::behaviours
