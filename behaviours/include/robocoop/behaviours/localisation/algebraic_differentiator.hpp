#pragma once
// Algebraic numerical differentiation (Mboup, Join, Fliess, Numerical Algorithms 2009): the n-th
// derivative of a noisy signal from a weighted integral of it over a causal window [t - T, t].
//
// With w(tau) = tau^a (1 - tau)^b, a = kappa + n, b = mu + n, tau in [0, 1] measured backward
// from t, the minimal (kappa, mu) estimator is
//   y^(n)(t - xi T) ~ (gamma / T^n) int_0^1 w^(n)(tau) y(t - T tau) dtau,
//   gamma = (a + b + 1)! / (a! b!),  xi = (a + 1) / (a + b + 2),
// which integrated by parts n times is the w-weighted mean of y^(n) over the window: exact when
// y^(n) is affine in time (y a polynomial of degree n + 1), at the weighted mean delay xi T.
//
// The affine estimator (the Jacobi expansion truncated after its first-degree term) fits
// y^(n)(t - T tau) ~ c0 + c1 (tau - xi) in the w-weighted least-squares sense and evaluates
// the line at any delay theta T: exact for the same polynomials at every theta, so the delay
// can be reduced (down to 0) at the cost of more noise:
//   K_theta(tau) = (1 / T^n) d^n/dtau^n [ w(tau) (1 / W0 + (theta - xi)(tau - xi) / W2) ],
//   W0 = int w,  W2 = int w (tau - xi)^2,
// and theta = xi gives back the minimal estimator. docs/localisation.md derives it.
//
// Discretely, with samples every Ts and M = T / Ts intervals, the integral is a quadrature over
// the M + 1 last samples (trapezoidal, or Simpson for even M): one weighted sum per sample.
#include <cstddef>
#include <optional>
#include <vector>

namespace robocoop::behaviours {

enum class Quadrature { trapezoidal, simpson };

struct DifferentiatorSpec {
  int order = 1;         // n: 0 (filtering), 1 or 2
  int kappa = 0;         // kappa >= 0
  int mu = 0;            // mu >= 0
  double window = 0.3;   // T, s
  double period = 0.01;  // Ts, s (T / Ts is rounded to a whole number of intervals)
  // The delay the estimate is for, as a fraction of T; none: the minimal estimator's xi.
  std::optional<double> delay;
  Quadrature quadrature = Quadrature::trapezoidal;
};

// xi = (kappa + n + 1) / (kappa + mu + 2 n + 2): the minimal estimator's delay over T.
double minimal_delay(int order, int kappa, int mu);

// The continuous kernel K(tau) on [0, 1] (in units of 1/s^n), as polynomial coefficients in
// tau, lowest degree first.
std::vector<double> differentiator_kernel(const DifferentiatorSpec& spec);

// The discrete weights w_0..w_M: estimate = sum_i w_i y(t - i Ts), y(t) the newest sample.
// Throws std::invalid_argument on an order outside 0..2, negative kappa or mu, a window shorter
// than two periods, Simpson with an odd number of intervals, a non-finite value.
std::vector<double> differentiator_weights(const DifferentiatorSpec& spec);

// A streaming estimator: push() one sample per period; the estimate is available once the window
// is full. One O(M) weighted sum per sample, over a contiguous copy of the window (each sample is
// stored twice in a buffer of 2 (M + 1)), with no allocation after construction.
class AlgebraicDifferentiator {
 public:
  explicit AlgebraicDifferentiator(const DifferentiatorSpec& spec);

  // Adds the newest sample (a non-finite one restarts the window: no estimate from it) and
  // returns the estimate for t - delay, if the window is full.
  std::optional<double> push(double y);
  void reset();

  bool ready() const { return count_ >= weights_.size(); }
  std::size_t taps() const { return weights_.size(); }  // M + 1
  // The delay of the estimate, s: delay fraction times T.
  double delay() const { return delay_; }
  const std::vector<double>& weights() const { return weights_; }

 private:
  std::vector<double> weights_;  // w_0 (newest) .. w_M (oldest)
  std::vector<double> buffer_;   // 2 (M + 1): the window twice, so it is always contiguous
  std::size_t head_ = 0;         // where the next sample goes, in [0, M + 1)
  std::size_t count_ = 0;
  double delay_ = 0.0;
};

}  // namespace robocoop::behaviours
