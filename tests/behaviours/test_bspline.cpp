// Clamped uniform B-splines (planning/bspline.hpp): the basis against its defining properties
// (partition of unity, clamped ends, the knot-span derivative identities) and its derivatives
// against finite differences of the values.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "robocoop/behaviours/planning/bspline.hpp"

namespace robocoop::behaviours {
namespace {

using Eigen::Vector2d;

struct Shape {
  int n;
  int p;
};

// Degrees 2, 3, 4, each with a Bezier (one span), a few spans and the most control points.
std::vector<Shape> shapes() {
  std::vector<Shape> out;
  for (int p = 2; p <= 4; ++p)
    for (int n : {p + 1, p + 2, 8, 11, kMaxControlPoints}) out.push_back({n, p});
  return out;
}

// Deterministic, irregular control points (no symmetry that could hide an index error).
std::vector<Vector2d> control_points(int n) {
  std::vector<Vector2d> pts;
  for (int i = 0; i < n; ++i) pts.emplace_back(std::sin(1.7 * i + 0.3) + 0.2 * i, std::cos(2.3 * i + 1.1) - 0.1 * i);
  return pts;
}

Vector2d value(const BSplineBasis& b, const std::vector<Vector2d>& pts, double s) {
  return evaluate_curve(b, pts.data(), s, 0).d[0];
}

TEST(BSplineBasis, RejectsInvalidShapes) {
  EXPECT_THROW(BSplineBasis(3, 3), std::invalid_argument);   // needs degree < control points
  EXPECT_THROW(BSplineBasis(5, 0), std::invalid_argument);   // degree >= 1
  EXPECT_THROW(BSplineBasis(8, kMaxSplineDegree + 1), std::invalid_argument);
  EXPECT_THROW(BSplineBasis(kMaxControlPoints + 1, 3), std::invalid_argument);
  EXPECT_NO_THROW(BSplineBasis(kMaxControlPoints, kMaxSplineDegree));
}

TEST(BSplineBasis, SpanIsTheUniformKnotInterval) {
  // Knots 0 (p+1 times), 1/I, ..., 1 (p+1 times), I = n - p intervals: span(s) = floor(s I),
  // the last span holding s = 1, values outside [0, 1] clamped.
  const BSplineBasis b(8, 3);  // I = 5
  EXPECT_EQ(b.span(0.0), 0);
  EXPECT_EQ(b.span(-0.5), 0);
  EXPECT_EQ(b.span(0.19), 0);
  EXPECT_EQ(b.span(0.21), 1);
  EXPECT_EQ(b.span(0.5), 2);
  EXPECT_EQ(b.span(0.79), 3);
  EXPECT_EQ(b.span(0.81), 4);
  EXPECT_EQ(b.span(1.0), 4);
  EXPECT_EQ(b.span(1.5), 4);
}

TEST(BSplineBasis, PartitionOfUnityAndNonNegativity) {
  for (const Shape& sh : shapes()) {
    const BSplineBasis b(sh.n, sh.p);
    for (int k = 0; k <= 400; ++k) {
      const double s = k / 400.0;
      const Eigen::MatrixXd D = b.dense(s, 3);
      ASSERT_EQ(D.rows(), 4);
      ASSERT_EQ(D.cols(), sh.n);
      // Sum of the basis is 1; so the sums of its derivatives are 0.
      EXPECT_NEAR(D.row(0).sum(), 1.0, 1e-12) << "n " << sh.n << " p " << sh.p << " s " << s;
      const double scale = std::pow(sh.p * (sh.n - sh.p), 3);
      for (int d = 1; d <= 3; ++d) EXPECT_NEAR(D.row(d).sum(), 0.0, 1e-10 * scale) << "d " << d << " s " << s;
      EXPECT_GE(D.row(0).minCoeff(), -1e-15);
      // Local support: exactly the p + 1 functions from span(s) may be non-zero.
      const int first = b.span(s);
      for (int i = 0; i < sh.n; ++i)
        if (i < first || i > first + sh.p) {
          EXPECT_EQ(D(0, i), 0.0);
        }
    }
  }
}

TEST(BSplineBasis, DenseAgreesWithEvaluateAndSampleAt) {
  const BSplineBasis b(9, 4);
  for (double s : {0.0, 0.13, 0.4, 0.61, 0.999, 1.0}) {
    BasisValues local;
    b.evaluate(s, 3, local);
    const Eigen::MatrixXd D = b.dense(s, 3);
    const BasisSample bs = sample_at(b, s);
    EXPECT_EQ(bs.first, b.span(s));
    EXPECT_EQ(bs.s, s);
    for (int d = 0; d <= 3; ++d)
      for (int j = 0; j <= 4; ++j) {
        EXPECT_EQ(D(d, bs.first + j), local(d, j));
        EXPECT_EQ(bs.value[static_cast<std::size_t>(d)][static_cast<std::size_t>(j)], local(d, j));
      }
  }
}

TEST(BSplineBasis, DenseAboveTheThirdDerivativeIsZero) {
  // dense(s, d) has rows 0..d; evaluate() stops at the third derivative, so the rows above it
  // should be 0 (a cubic's fourth derivative is 0 anyway) and rows 0..3 as for dense(s, 3).
  const BSplineBasis b(8, 3);
  const Eigen::MatrixXd D5 = b.dense(0.4, 5), D3 = b.dense(0.4, 3);
  ASSERT_EQ(D5.rows(), 6);
  EXPECT_LT((D5.topRows(4) - D3).norm(), 1e-12) << "dense(0.4, 5):\n" << D5 << "\ndense(0.4, 3):\n" << D3;
  EXPECT_EQ(D5.bottomRows(2).norm(), 0.0);
}

TEST(BSplineCurve, ClampedEndsInterpolateFirstAndLastControlPoints) {
  for (const Shape& sh : shapes()) {
    const BSplineBasis b(sh.n, sh.p);
    const auto pts = control_points(sh.n);
    EXPECT_LT((value(b, pts, 0.0) - pts.front()).norm(), 1e-14) << sh.n << " " << sh.p;
    EXPECT_LT((value(b, pts, 1.0) - pts.back()).norm(), 1e-13) << sh.n << " " << sh.p;
    // End tangents point along the end legs of the control polygon, with |C'| = p I |leg|.
    const int I = sh.n - sh.p;
    const CurvePoint c0 = evaluate_curve(b, pts.data(), 0.0);
    const CurvePoint c1 = evaluate_curve(b, pts.data(), 1.0);
    EXPECT_LT((c0.d[1] - sh.p * I * (pts[1] - pts[0])).norm(), 1e-10);
    EXPECT_LT((c1.d[1] - sh.p * I * (pts[sh.n - 1] - pts[sh.n - 2])).norm(), 1e-10);
  }
}

TEST(BSplineCurve, AffineInvarianceReproducesALine) {
  // Control points evenly spaced on a line (at the Greville abscissae) reproduce the line
  // with constant speed: C(s) = a + s (b - a) exactly, C' = b - a, C'' = C''' = 0.
  for (const Shape& sh : shapes()) {
    const BSplineBasis b(sh.n, sh.p);
    const int I = sh.n - sh.p;
    const Vector2d a(-1.0, 2.0), e(3.0, 0.5);
    std::vector<Vector2d> pts;
    for (int i = 0; i < sh.n; ++i) {
      double g = 0.0;  // Greville abscissa: mean of knots i+1..i+p
      for (int j = i + 1; j <= i + sh.p; ++j) g += j <= sh.p ? 0.0 : (j >= sh.n ? 1.0 : double(j - sh.p) / I);
      pts.push_back(a + (g / sh.p) * (e - a));
    }
    for (double s : {0.0, 0.07, 0.33, 0.5, 0.91, 1.0}) {
      const CurvePoint c = evaluate_curve(b, pts.data(), s);
      EXPECT_LT((c.d[0] - (a + s * (e - a))).norm(), 1e-12);
      EXPECT_LT((c.d[1] - (e - a)).norm(), 1e-10);
      EXPECT_LT(c.d[2].norm(), 1e-8);
      EXPECT_LT(c.d[3].norm(), 1e-6);
    }
  }
}

// Parameters well inside a knot span, so that s +- 2h stays in it (the curve is a polynomial
// there and the finite differences converge).
std::vector<double> interior_parameters(int intervals) {
  std::vector<double> out;
  for (int i = 0; i < intervals; ++i)
    for (double f : {0.37, 0.5, 0.71}) out.push_back((i + f) / intervals);
  return out;
}

TEST(BSplineCurve, DerivativesMatchFiniteDifferencesOfTheValues) {
  for (const Shape& sh : shapes()) {
    const BSplineBasis b(sh.n, sh.p);
    const auto pts = control_points(sh.n);
    const int I = sh.n - sh.p;
    // The d-th derivative is of order (p I)^d times the control points' size.
    const auto scale = [&](int d) { return std::pow(double(sh.p * I), d); };
    for (double s : interior_parameters(I)) {
      const CurvePoint c = evaluate_curve(b, pts.data(), s);
      // First derivative: central difference, h = 1e-5 (error ~ h^2 C''' / 6).
      {
        const double h = 1e-5;
        const Vector2d fd = (value(b, pts, s + h) - value(b, pts, s - h)) / (2 * h);
        EXPECT_LT((fd - c.d[1]).norm(), 1e-6 * scale(1)) << "d1 n " << sh.n << " p " << sh.p << " s " << s;
      }
      // Second: second central difference, h = 1e-3 (error ~ h^2 C'''' / 12).
      {
        const double h = 1e-3;
        const Vector2d fd = (value(b, pts, s + h) - 2.0 * value(b, pts, s) + value(b, pts, s - h)) / (h * h);
        EXPECT_LT((fd - c.d[2]).norm(), 1e-4 * scale(2)) << "d2 n " << sh.n << " p " << sh.p << " s " << s;
      }
      // Third: the five-point central difference, h = 1e-2 (exact for degree <= 4 up to round-off).
      {
        const double h = 1e-2 / I;
        const Vector2d fd = (value(b, pts, s + 2 * h) - 2.0 * value(b, pts, s + h) + 2.0 * value(b, pts, s - h) -
                             value(b, pts, s - 2 * h)) /
                            (2 * h * h * h);
        EXPECT_LT((fd - c.d[3]).norm(), 1e-4 * scale(3)) << "d3 n " << sh.n << " p " << sh.p << " s " << s;
      }
    }
  }
}

TEST(BSplineCurve, DerivativesMatchFiniteDifferencesOfTheLowerDerivative) {
  // Each derivative from the one below it, h = 1e-6 (error ~ h^2 times two orders up).
  for (const Shape& sh : shapes()) {
    const BSplineBasis b(sh.n, sh.p);
    const auto pts = control_points(sh.n);
    const int I = sh.n - sh.p;
    const double h = 1e-6;
    for (double s : interior_parameters(I)) {
      const CurvePoint c = evaluate_curve(b, pts.data(), s);
      const CurvePoint cp = evaluate_curve(b, pts.data(), s + h);
      const CurvePoint cm = evaluate_curve(b, pts.data(), s - h);
      for (int d = 1; d <= 3; ++d) {
        const Vector2d fd = (cp.d[d - 1] - cm.d[d - 1]) / (2 * h);
        EXPECT_LT((fd - c.d[d]).norm(), 1e-7 * std::pow(double(sh.p * I), d + 1))
            << "d " << d << " n " << sh.n << " p " << sh.p << " s " << s;
      }
    }
  }
}

TEST(BSplineCurve, DerivativesAboveTheDegreeVanish) {
  // A quadratic has no third derivative; the linear B-spline has no second.
  const BSplineBasis quad(6, 2);
  const auto pts = control_points(6);
  for (double s : {0.1, 0.45, 0.8}) EXPECT_EQ(evaluate_curve(quad, pts.data(), s).d[3].norm(), 0.0);
  const BSplineBasis lin(5, 1);
  for (double s : {0.1, 0.45, 0.8}) {
    EXPECT_EQ(evaluate_curve(lin, pts.data(), s).d[2].norm(), 0.0);
    EXPECT_EQ(evaluate_curve(lin, pts.data(), s).d[3].norm(), 0.0);
  }
}

TEST(BSplineBasis, DerivativeIdentitiesAtTheStart) {
  // B1(0, 0) = -B1(0, 1) = p / u_{p+1} = p I (the first knot span is 1 / I); the others 0.
  // Second derivative: C''(0) = p (p-1) / u_{p+1} [(P2 - P1) / u_{p+2} - (P1 - P0) / u_{p+1}],
  // with u_{p+1} = 1 / I, u_{p+2} = min(2 / I, 1).
  for (const Shape& sh : shapes()) {
    const BSplineBasis b(sh.n, sh.p);
    const int I = sh.n - sh.p;
    const BasisSample bs = sample_at(b, 0.0);
    EXPECT_EQ(bs.first, 0);
    EXPECT_NEAR(bs.value[1][0], -double(sh.p * I), 1e-10);
    EXPECT_NEAR(bs.value[1][1], double(sh.p * I), 1e-10);
    for (int j = 2; j <= sh.p; ++j) EXPECT_EQ(bs.value[1][static_cast<std::size_t>(j)], 0.0);
    const double u1 = 1.0 / I, u2 = std::min(2.0 / I, 1.0);
    const double k = sh.p * (sh.p - 1) / u1;
    EXPECT_NEAR(bs.value[2][0], k / u1, 1e-9 * k / u1);
    EXPECT_NEAR(bs.value[2][1], -k * (1.0 / u2 + 1.0 / u1), 1e-9 * k / u1);
    EXPECT_NEAR(bs.value[2][2], k / u2, 1e-9 * k / u1);
    // Values: only the first function is non-zero at s = 0 (clamped).
    EXPECT_EQ(bs.value[0][0], 1.0);
    for (int j = 1; j <= sh.p; ++j) EXPECT_EQ(bs.value[0][static_cast<std::size_t>(j)], 0.0);
    // And symmetrically at the end: B1(1, n-1) = -B1(1, n-2) = p I.
    const BasisSample be = sample_at(b, 1.0);
    EXPECT_EQ(be.first, sh.n - sh.p - 1);
    EXPECT_NEAR(be.value[1][static_cast<std::size_t>(sh.p)], double(sh.p * I), 1e-10);
    EXPECT_NEAR(be.value[1][static_cast<std::size_t>(sh.p - 1)], -double(sh.p * I), 1e-10);
    EXPECT_NEAR(be.value[0][static_cast<std::size_t>(sh.p)], 1.0, 1e-15);
  }
}

TEST(BSplineBasis, SampleBasisSpreadsSamplesEvenlyIncludingBothEnds) {
  const BSplineBasis b(8, 3);
  for (int k : {2, 3, 14, 140}) {
    const SampledBasis sb = sample_basis(b, k);
    ASSERT_EQ(static_cast<int>(sb.size()), k);
    EXPECT_EQ(sb.front().s, 0.0);
    EXPECT_EQ(sb.back().s, 1.0);
    for (int i = 0; i < k; ++i) {
      const double s = static_cast<double>(i) / (k - 1);
      EXPECT_NEAR(sb[static_cast<std::size_t>(i)].s, s, 1e-15);
      const BasisSample ref = sample_at(b, sb[static_cast<std::size_t>(i)].s);
      EXPECT_EQ(sb[static_cast<std::size_t>(i)].first, ref.first);
      for (int d = 0; d < 4; ++d)
        for (int j = 0; j <= 3; ++j)
          EXPECT_EQ(sb[static_cast<std::size_t>(i)].value[static_cast<std::size_t>(d)][static_cast<std::size_t>(j)],
                    ref.value[static_cast<std::size_t>(d)][static_cast<std::size_t>(j)]);
    }
  }
}

TEST(BSplineBasis, SampleAtForDegreeBelowThreeHasZeroHigherRows) {
  // A quadratic's third derivative is identically 0: sample_at fills that row with zeros.
  const BSplineBasis b(6, 2);
  const BasisSample bs = sample_at(b, 0.42);
  for (int j = 0; j <= 2; ++j) EXPECT_EQ(bs.value[3][static_cast<std::size_t>(j)], 0.0);
  // Row 2 is the (constant within the span) second derivative: it sums to 0 and is not all 0.
  EXPECT_NEAR(bs.value[2][0] + bs.value[2][1] + bs.value[2][2], 0.0, 1e-10);
  EXPECT_GT(std::abs(bs.value[2][0]) + std::abs(bs.value[2][1]), 1.0);
}

}  // namespace
}  // namespace robocoop::behaviours
