#include "robocoop/behaviours/planning/section_program.hpp"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <limits>
#include <numbers>

#include "robocoop/behaviours/models/unicycle.hpp"

namespace robocoop::behaviours {

using Eigen::Vector2d;

namespace {

double cross(const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
Vector2d perp_a(const Vector2d& v) { return {v.y(), -v.x()}; }  // d(a x b)/da = (b.y, -b.x)
Vector2d perp_b(const Vector2d& v) { return {-v.y(), v.x()}; }  // d(a x b)/db = (-a.y, a.x)

constexpr double kRestSpeed = 1e-3;   // m/s: below this the start counts as at rest
constexpr double kRateEps = 1e-4;     // (1 % of v_max)^2, relative: the floor of the normalisers
constexpr double kHeadingScale = 0.1;  // m: the goal-heading rows are in units of this
constexpr double kStartSlack = 0.01;   // m: below the clearance a start already has
constexpr int kReachChecks = 40;       // times along the horizon where a neighbour's reach is checked
constexpr double kReachSlack = 1.05;   // on v_max: the limit holds at the samples, within tolerance between
constexpr double kScreenSlack = 0.02;  // m, on top of the bounds on where the section can be, when screening rows

// Knot j of the clamped uniform knot vector of n control points, degree p, on [0, 1].
double knot(int j, int n, int p) { return j <= p ? 0.0 : (j >= n ? 1.0 : static_cast<double>(j - p) / (n - p)); }

// Greville abscissa of control point i: where it "sits" along the parameter.
double greville(int i, int n, int p) {
  const int intervals = n - p;
  double sum = 0.0;
  for (int j = i + 1; j <= i + p; ++j) sum += j <= p ? 0.0 : (j >= n ? 1.0 : static_cast<double>(j - p) / intervals);
  return sum / p;
}

}  // namespace

struct SectionProgram::Curve {
  std::array<Vector2d, kMaxControlPoints> P;
  int n = 0;
  double T = 1.0;
  double inv[4] = {1.0, 1.0, 1.0, 1.0};  // T^-d
};

// One constraint row: its value and its partials with respect to z, z', z'', z''' at the
// sample and, directly, to the duration (what moves with time: a neighbour's section).
struct Row {
  double g = 0.0;
  Vector2d dz[4] = {Vector2d::Zero(), Vector2d::Zero(), Vector2d::Zero(), Vector2d::Zero()};
  double dT = 0.0;
};

namespace {

// A car's curvature bound |k| <= K (k = q / |z'|^3, q = z' x z'', m = |z'|^2) as two rows,
//   (+-q - K m^(3/2)) / (K G^(3/2)),  G = m + eps v_max^2,
// each of the sign of +-k - K. Like the rate rows they never divide by the speed: the
// normaliser keeps them of order one down to rest, where both hold (0 <= 0).
template <class Emit>
void curvature_rows(const Vector2d& a, const Vector2d& b, double K, double G, const Emit& emit) {
  const double m = a.squaredNorm(), q = cross(a, b);
  const double root_m = std::sqrt(m), root_G = std::sqrt(G);
  const double H = K * G * root_G;
  const Vector2d Ha = 3.0 * K * root_G * a;  // d(G^(3/2))/da = 3 G^(1/2) a
  for (const double sign : {1.0, -1.0}) {
    const double F = sign * q - K * m * root_m;
    const Vector2d Fa = sign * perp_a(b) - 3.0 * K * root_m * a, Fb = sign * perp_b(a);
    Row k;
    k.g = F / H;
    k.dz[1] = (Fa * H - F * Ha) / (H * H);
    k.dz[2] = Fb / H;
    emit(k);
  }
}

}  // namespace

SectionProgram::SectionProgram(const PlanningProblem& problem, const FlatnessPlannerParams& params,
                               const BSplineBasis& basis, std::span<const BasisSample> samples,
                               const BasisSample& at_start, bool final_approach)
    : problem_(problem),
      params_(params),
      basis_(basis),
      cost_samples_(samples),
      samples_(samples.begin(), samples.end()),
      at_start_(at_start),
      final_(final_approach && problem.goal) {
  const int n = basis.control_points();
  const Vector2d p0(problem.from.pose.x, problem.from.pose.y);
  heading_ = Vector2d(std::cos(problem.from.pose.theta), std::sin(problem.from.pose.theta));
  const Vector2d& heading = heading_;
  const double v0 = std::clamp(problem.from.twist.v, 0.0, problem.limits.v_max);
  at_rest_ = v0 < kRestSpeed;
  // z'(0) = (B1(0, 0) P0 + B1(0, 1) P1) / T with B1(0, 0) = -B1(0, 1): P1 = P0 + v0 h T / B1(0, 1).
  const double c1 = at_start.value[1][1];
  points_.assign(static_cast<std::size_t>(n), Point{-1, p0, Vector2d::Zero()});
  points_[1].per_duration = heading * (at_rest_ ? 0.0 : v0) / c1;
  if (!final_) points_[1].fixed = p0 + points_[1].per_duration * problem.horizon;
  // A final section ends on the goal at rest: its last three control points there (z' = z'' = 0
  // at the end, so it slows down smoothly), or two when there are too few control points.
  const int end_fixed = final_ ? (n >= 7 ? 3 : 2) : 0;
  for (int i = n - end_fixed; i < n; ++i) points_[static_cast<std::size_t>(i)].fixed = *problem.goal;
  for (int i = 2; i < n - end_fixed; ++i) {
    points_[static_cast<std::size_t>(i)].var = variables_;
    variables_ += 2;
  }
  if (final_) duration_var_ = variables_++;
  goal_heading_ = final_ && problem.goal_heading && n - end_fixed - 1 >= 2;
  straight_start_ = at_rest_ && problem.max_curvature;

  // The time cost's aim: the given one, or a point lookahead T_p v_max along the goal line.
  target_ = p0;
  if (problem.aim) {
    target_ = *problem.aim;
  } else if (problem.goal) {
    const Vector2d to = *problem.goal - p0;
    const double reach = params.lookahead * problem.horizon * problem.limits.v_max;
    target_ = to.norm() > reach ? Vector2d(p0 + reach * to.normalized()) : *problem.goal;
  }
  // Only what the section can reach is constrained.
  longest_ = final_ ? duration_bound(1.0) : problem.horizon;
  const double longest = longest_;
  const double reach = problem.limits.v_max * longest + problem.radius + params.safety_margin + 0.5;
  // A start already closer than the clearance (noise, a late detection) is not infeasible:
  // the clearance asked starts from what the start has, less a little, and grows linearly to
  // the full one at the end of the horizon, so that the robot moves away (and does not settle
  // where it is, as a clearance lowered once and for all would let it).
  const double R = problem.radius + params.safety_margin;
  const auto clearance = [&](double at_start) { return std::min(R, at_start - kStartSlack); };
  for (std::size_t o = 0; o < problem.obstacles.size(); ++o) {
    const double d = signed_distance(p0, problem.obstacles[o]);
    if (d < reach) {
      obstacles_.push_back(static_cast<int>(o));
      clearances_.push_back(clearance(d));
    }
  }
  if (problem.bounds) {
    const auto& [lo, hi] = *problem.bounds;
    const double d[4] = {p0.x() - lo.x(), hi.x() - p0.x(), p0.y() - lo.y(), hi.y() - p0.y()};
    for (int k = 0; k < 4; ++k) {
      walls_[static_cast<std::size_t>(k)] = d[k] < reach;
      wall_clearances_[static_cast<std::size_t>(k)] = clearance(d[k]);
    }
  }
  // The deviation from the intuitive section: on the control points when both sections share
  // the basis (the usual case: planned at the same tau over the same horizon), else sampled.
  const Section* own = problem.intuitive;
  deviation_on_points_ = own && !final_ && own->kind == Section::Kind::spline && own->count == n &&
                         own->degree == basis.degree() && own->start == problem.start &&
                         own->duration == problem.horizon;
  per_sample_ = 4 + (problem.max_curvature ? 2 : 0) + static_cast<int>(obstacles_.size()) +
                static_cast<int>(std::count(walls_.begin(), walls_.end(), true)) +
                (own && !deviation_on_points_ ? 1 : 0);
  // A neighbour brings its rows only where they can matter: separation when its section comes
  // within reach of this one (|z_j(t) - z_i(tau)| - v_max (t - tau) <= separation, with some
  // slack), the radio range when it can get out of range.
  for (const PlannedNeighbour& nb : problem.neighbours) {
    bool near = false, far = false;
    for (int k = 0; k <= kReachChecks; ++k) {
      const double dt = longest * k / kReachChecks;
      const double d = (flat_at(nb.trajectory, problem.start + dt).z - p0).norm();
      const double travel = kReachSlack * problem.limits.v_max * dt + 0.05;
      near = near || d - travel <= problem.radius + nb.radius + params.neighbour_margin;
      far = far || d + travel >= problem.comm_range - params.neighbour_margin;
    }
    const bool soft = problem.soft_separation && !final_;
    avoid_.push_back(nb.avoid && near && !soft);
    soft_.push_back(nb.avoid && near && soft);
    // As for obstacles, a start already closer than the separation asks it from what it has
    // (less a little), growing to the full one at the end of the horizon: otherwise two robots
    // that came too close could never plan apart again, and would stand braking for good.
    const double apart = problem.radius + nb.radius + params.neighbour_margin;
    separations_.push_back(std::min(apart, (flat_at(nb.trajectory, problem.start).z - p0).norm() - kStartSlack));
    connect_.push_back(nb.stay_connected && far);
    per_sample_ += (avoid_.back() ? 1 : 0) + (connect_.back() ? 1 : 0);
  }
  // The speed limit also on the derivative's control points (n - 1 rows, below).
  if (!problem.max_curvature && !final_ && v0 < 0.5 * problem.limits.a_max * problem.update_period) {
    // The heading at a time t of the executed part can be at most w_max t off the start's (the
    // turn rate is bounded and the heading continuous), and the flat output's heading is the
    // way z' points: rows keep z' within that cone at the samples of [0, T_c] (while the turn is
    // short of a quarter). The rate rows cannot see a section that stops and goes back the way
    // it came (along a line, z' x z'' = 0: no turn rate), nor one that sets off from rest
    // backwards or sideways (z''(0) = 0, and z''' pointing anywhere): the reference's heading
    // then jumped by up to pi, and the tracker drove the robot in reverse into a neighbour. (A
    // car's start from rest is straight, h x z'''(0) = 0, and its heading follows its curvature
    // bound.) Only a start slow enough to stop within T_c can do either there; 10 % on w_max
    // leaves the turn-rate rows, which hold within tolerance, the binding ones. (Not for a final
    // section: its times move with its free duration, and a cone at the shortest one would be
    // too narrow; it is planned once, from the end of a receding one.)
    for (std::size_t k = 0; k < samples_.size(); ++k) {
      const double t = samples_[k].s * problem.horizon;
      const double turn = 1.1 * problem.limits.w_max * t;
      if (t <= 0.0 || t > problem.update_period + 1e-9 || turn >= 0.5 * std::numbers::pi) continue;
      departure_.push_back({k, std::cos(turn)});
    }
  }
  extra_rows_ = (at_rest_ ? 2 : 0) + static_cast<int>(departure_.size()) + (goal_heading_ ? 1 : 0) + (n - 1) +
                (deviation_on_points_ ? variables_ / 2 : 0);
  cache_others(0);
  screen(0);
}

void SectionProgram::screen(std::size_t from_sample) {
  // Wherever the section is feasible, z(t) at a sample lies in two discs: about the start,
  // of radius v_max t (the speed rows on the derivative's control points bound |z'| all along,
  // by the convex hull property), and, for a planned section bounded about its intuitive one,
  // about the intuitive section's point, of radius max_deviation (the bound on the control
  // points, extra_rows()). A clearance is 1-Lipschitz in the position: a row that holds with a
  // disc's radius to spare at its centre holds all over the feasible set, and cannot bind.
  // It is left out of the solver's program (SLSQP's subproblems grow with the rows), not out
  // of the dense check (violation_at) that judges the result. The slacks cover the tolerances.
  const std::size_t per = static_cast<std::size_t>(per_sample_);
  keep_.resize(samples_.size() * per, 1);
  first_row_.resize(samples_.size());
  const Vector2d p0(problem_.from.pose.x, problem_.from.pose.y);
  const double R = problem_.radius + params_.safety_margin;
  const std::size_t others = problem_.neighbours.size() + 1;
  const int p = basis_.degree();
  struct Disc {
    Vector2d centre;
    double radius;
  };
  for (std::size_t k = from_sample; k < samples_.size(); ++k) {
    const BasisSample& bs = samples_[k];
    Disc discs[2] = {{p0, kReachSlack * problem_.limits.v_max * bs.s * longest_ + kScreenSlack}, {p0, 0.0}};
    int count = 1;
    if (deviation_on_points_) {
      Vector2d zi = Vector2d::Zero();
      for (int j = 0; j <= p; ++j)
        zi += bs.value[0][static_cast<std::size_t>(j)] * problem_.intuitive->points[static_cast<std::size_t>(bs.first + j)];
      discs[count++] = {zi, 1.05 * params_.max_deviation + kScreenSlack};
    }
    // Whether a row cannot bind: in some disc, `room(centre) - radius` is more than `needed`.
    const auto holds = [&](const auto& room, double needed) {
      for (int i = 0; i < count; ++i)
        if (room(discs[i].centre) - discs[i].radius > needed) return true;
      return false;
    };
    char* keep = keep_.data() + k * per;
    // The speed row stays at every sample (the rows on the derivative's control points imply
    // it, but without its margin the 32-robot swap jams). The turn-rate and acceleration rows
    // of a base sample stay at every rate_every-th one only (thinned_rates()).
    const bool rates = !thinned_rates() || k >= cost_samples_.size() ||
                       (k + 1) % static_cast<std::size_t>(params_.rate_every) == 0;
    for (std::size_t r = 1; r < 4; ++r) keep[r] = rates ? 1 : 0;
    std::size_t slot = 4 + (problem_.max_curvature ? 2 : 0);
    for (std::size_t i = 0; i < obstacles_.size(); ++i) {
      const Obstacle& o = problem_.obstacles[static_cast<std::size_t>(obstacles_[i])];
      const double needed = clearances_[i] + (R - clearances_[i]) * bs.s;
      keep[slot++] = !holds([&](const Vector2d& c) { return signed_distance(c, o); }, needed);
    }
    if (problem_.bounds) {
      const auto& [lo, hi] = *problem_.bounds;
      for (std::size_t w = 0; w < 4; ++w) {
        if (!walls_[w]) continue;
        const double needed = wall_clearances_[w] + (R - wall_clearances_[w]) * bs.s;
        const auto room = [&](const Vector2d& c) {
          const double r[4] = {c.x() - lo.x(), hi.x() - c.x(), c.y() - lo.y(), hi.y() - c.y()};
          return r[w];
        };
        keep[slot++] = !holds(room, needed);
      }
    }
    for (std::size_t i = 0; i < problem_.neighbours.size(); ++i) {
      // A final section's neighbours move with its free duration: their rows stay.
      const auto at = [&](const Vector2d& c) { return (c - others_[k * others + i].z).norm(); };
      if (avoid_[i]) keep[slot++] = final_ || !holds(at, separation(i, bs.s));
      if (connect_[i])
        keep[slot++] = final_ || !holds([&](const Vector2d& c) { return -at(c); },
                                        -(problem_.comm_range - params_.neighbour_margin));
    }
  }
  int row = 0;
  for (std::size_t k = 0; k < samples_.size(); ++k) {
    first_row_[k] = row;
    row += static_cast<int>(std::count(keep_.begin() + static_cast<std::ptrdiff_t>(k * per),
                                       keep_.begin() + static_cast<std::ptrdiff_t>((k + 1) * per), 1));
  }
  sample_rows_ = row;
}

double SectionProgram::separation(std::size_t neighbour, double s) const {
  const double full = problem_.radius + problem_.neighbours[neighbour].radius + params_.neighbour_margin;
  return separations_[neighbour] + (full - separations_[neighbour]) * s;
}

void SectionProgram::cache_others(std::size_t from_sample) {
  // Where the others are at the samples does not depend on the variables unless the duration
  // is one (a final section): then it is evaluated with each row.
  if (final_) return;
  const std::size_t per = problem_.neighbours.size() + 1;
  others_.resize(samples_.size() * per);
  for (std::size_t k = from_sample; k < samples_.size(); ++k) {
    const double t = problem_.start + samples_[k].s * problem_.horizon;
    for (std::size_t i = 0; i < problem_.neighbours.size(); ++i)
      if (avoid_[i] || connect_[i]) others_[k * per + i] = flat_at(problem_.neighbours[i].trajectory, t);
    if (problem_.intuitive && !deviation_on_points_) others_[k * per + per - 1] = flat_at(*problem_.intuitive, t);
  }
}

void SectionProgram::add_samples(std::span<const BasisSample> more) {
  const std::size_t before = samples_.size();
  samples_.insert(samples_.end(), more.begin(), more.end());
  cache_others(before);
  screen(before);
}

double SectionProgram::duration(const double* x) const { return final_ ? x[duration_var_] : problem_.horizon; }

SectionProgram::Curve SectionProgram::curve(const double* x) const {
  Curve c;
  c.n = static_cast<int>(points_.size());
  c.T = duration(x);
  for (int d = 1; d < 4; ++d) c.inv[d] = c.inv[d - 1] / c.T;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const Point& pt = points_[i];
    c.P[i] = pt.var >= 0 ? Vector2d(x[pt.var], x[pt.var + 1])
                         : Vector2d(pt.fixed + (final_ ? Vector2d(pt.per_duration * c.T) : Vector2d::Zero()));
  }
  return c;
}

std::vector<double> SectionProgram::lower_bounds() const { return bounds(-1.0); }

std::vector<double> SectionProgram::upper_bounds() const { return bounds(1.0); }

double SectionProgram::duration_bound(double side) const {
  const double dist = (*problem_.goal - Vector2d(problem_.from.pose.x, problem_.from.pose.y)).norm();
  return side < 0.0 ? std::max(0.5 * problem_.update_period, dist / problem_.limits.v_max)
                    : std::max(4.0 * problem_.horizon, 6.0 * dist / problem_.limits.v_max);
}

std::vector<double> SectionProgram::bounds(double side) const {
  std::vector<double> b(static_cast<std::size_t>(variables_), side * 1e9);
  const Vector2d p0(problem_.from.pose.x, problem_.from.pose.y);
  if (final_) b[static_cast<std::size_t>(duration_var_)] = duration_bound(side);
  // Boxes that hold the feasible set, so that SLSQP's steps stay within them (its first step,
  // on an identity Hessian, would go metres away): the speed rows on the derivative's control
  // points put P_i within sum_j<i v_max T / c_j of P1 (P0 for a final section, whose P1 moves
  // with the duration), and the deviation rows within max_deviation of the intuitive P_i.
  const int n = basis_.control_points(), p = basis_.degree();
  const double T = longest_;
  const Vector2d from = final_ ? p0 : points_[1].fixed;
  double reach = final_ ? kReachSlack * problem_.limits.v_max * T * (knot(0 + p + 1, n, p) - knot(0 + 1, n, p)) / p : 0.0;
  for (int i = 2; i < n; ++i) {
    reach += kReachSlack * problem_.limits.v_max * T * (knot(i - 1 + p + 1, n, p) - knot(i - 1 + 1, n, p)) / p;
    const Point& pt = points_[static_cast<std::size_t>(i)];
    if (pt.var < 0) continue;
    for (int a = 0; a < 2; ++a) {
      double edge = from[a] + side * reach;
      if (deviation_on_points_) {
        // The intersection, unless it is empty (an intuitive section off this start's reach:
        // then the program is infeasible, and the reach alone bounds the solver's steps).
        const double q = problem_.intuitive->points[static_cast<std::size_t>(i)][a];
        const double e = 1.05 * params_.max_deviation;
        const bool meets = q - e <= from[a] + reach && q + e >= from[a] - reach;
        if (meets) edge = side < 0.0 ? std::max(edge, q - e) : std::min(edge, q + e);
      }
      b[static_cast<std::size_t>(pt.var + a)] = edge;
    }
  }
  return b;
}

std::vector<double> SectionProgram::initial(const Section* warm, double turn) const {
  std::vector<double> x(static_cast<std::size_t>(variables_), 0.0);
  const int n = basis_.control_points(), p = basis_.degree();
  const Vector2d p0(problem_.from.pose.x, problem_.from.pose.y);
  double T = problem_.horizon;
  if (final_) {
    const double dist = (*problem_.goal - p0).norm();
    T = std::clamp(2.0 * dist / problem_.limits.v_max + 1.0, duration_bound(-1.0), duration_bound(1.0));
    x[static_cast<std::size_t>(duration_var_)] = T;
  }
  const Vector2d p1 = points_[1].fixed + (final_ ? Vector2d(points_[1].per_duration * T) : Vector2d::Zero());
  Vector2d end = final_ ? *problem_.goal : target_;
  if (turn != 0.0) {
    // The aim turned about the start: a detour to one side.
    const Vector2d d = end - p1;
    const double c = std::cos(turn), s = std::sin(turn);
    end = p1 + Vector2d(c * d.x() - s * d.y(), s * d.x() + c * d.y());
  }
  // A warm start on this program's own basis and times (the planned step's intuitive section)
  // is taken as it is: its control points, not a fit of them.
  const bool same_basis = warm && warm->kind == Section::Kind::spline && !final_ && warm->count == n &&
                          warm->degree == p && warm->start == problem_.start && warm->duration == T;
  const double xi1 = greville(1, n, p);
  // A car cannot take the straight line's corner at P1: its guess is the way it could drive.
  const bool along_arc = problem_.max_curvature && !(warm && warm->valid());
  const Arc arc = along_arc ? car_arc(p1, end) : Arc{};
  for (int i = 2; i < n; ++i) {
    const Point& pt = points_[static_cast<std::size_t>(i)];
    if (pt.var < 0) continue;
    const double xi = greville(i, n, p);
    Vector2d guess;
    if (same_basis) {
      guess = warm->points[static_cast<std::size_t>(i)];
    } else if (warm && warm->valid()) {
      guess = flat_at(*warm, problem_.start + xi * T).z;
    } else if (along_arc) {
      // Along it as the straight guess goes along the line (the whole way to a goal), at most
      // at 0.9 v_max.
      const double share = std::clamp((xi - xi1) / (1.0 - xi1), 0.0, 1.0);
      const double length =
          final_ ? arc.length : std::min(0.7 * arc.length, 0.9 * problem_.limits.v_max * T);
      const Pose2 on =
          integrate_unicycle(arc.from, {share * length, share * length * arc.curvature}, 1.0);
      guess = {on.x, on.y};
    } else {
      // Along a straight line from P1 toward the aim, at a moderate speed: no further than the
      // start's speed and the acceleration limit can take it in the horizon (from rest, a guess
      // at cruising speed breaks the acceleration rows by far, and SLSQP may not recover).
      const double share = std::clamp((xi - xi1) / (1.0 - xi1), 0.0, 1.0);
      const double v0 = std::max(0.0, problem_.from.twist.v), V = problem_.limits.v_max;
      const double t_full = std::max(0.0, (V - v0) / problem_.limits.a_max);
      const double reachable = t_full >= T ? v0 * T + 0.5 * problem_.limits.a_max * T * T
                                           : V * T - 0.5 * (V - v0) * t_full;
      const Vector2d way = end - p1;
      const double length = std::min(0.7 * way.norm(), 0.9 * reachable);
      const Vector2d far = final_ ? end : Vector2d(p1 + (way.norm() > 1e-9 ? Vector2d(length * way.normalized()) : Vector2d::Zero()));
      guess = p1 + share * (far - p1);
    }
    x[static_cast<std::size_t>(pt.var)] = guess.x();
    x[static_cast<std::size_t>(pt.var) + 1] = guess.y();
  }
  return x;
}

std::vector<double> SectionProgram::initial_along_the_arc() const {
  std::vector<double> x = initial(nullptr);
  if (final_) return x;
  const int n = basis_.control_points(), p = basis_.degree();
  const double v0 = std::clamp(problem_.from.twist.v, 0.0, problem_.limits.v_max);
  const double T = problem_.horizon;
  const double curvature = v0 > kRestSpeed ? problem_.from.twist.w / v0 : 0.0;
  // Slowing at a constant rate to rest at the end: the way is v0 T / 2.
  const double length = 0.5 * v0 * T;
  const double xi1 = greville(1, n, p);
  const Vector2d p1 = points_[1].fixed;
  const Pose2 from{p1.x(), p1.y(), problem_.from.pose.theta};
  for (int i = 2; i < n; ++i) {
    const Point& pt = points_[static_cast<std::size_t>(i)];
    if (pt.var < 0) continue;
    // The share of the way covered by the Greville abscissa's time, slowing linearly.
    const double u = std::clamp((greville(i, n, p) - xi1) / (1.0 - xi1), 0.0, 1.0);
    const double along = length * u * (2.0 - u);
    const Pose2 on = integrate_unicycle(from, {along, along * curvature}, 1.0);
    x[static_cast<std::size_t>(pt.var)] = on.x;
    x[static_cast<std::size_t>(pt.var) + 1] = on.y;
  }
  return x;
}

SectionProgram::Arc SectionProgram::car_arc(const Vector2d& from, const Vector2d& end) const {
  // The circle tangent to the start heading through `end`: curvature 2 sin(e) / d, length to
  // `end` d e / sin(e), e the bearing of `end` off the heading, d its distance. Beyond the
  // bound, or with `end` behind (the circle would be the long way round), the tightest arc
  // toward it, as long as the straight way.
  const double K = *problem_.max_curvature;
  const Vector2d to = end - from;
  const double d = to.norm();
  const double e =
      d > 0.0 ? wrap_angle(std::atan2(to.y(), to.x()) - problem_.from.pose.theta) : 0.0;
  const double needed = d > 0.0 ? 2.0 * std::sin(e) / d : 0.0;
  const double length = std::abs(e) < 1e-6 ? d : d * e / std::sin(e);
  if (std::abs(needed) <= K && std::abs(e) <= 0.5 * std::numbers::pi)
    return Arc{{from.x(), from.y(), problem_.from.pose.theta}, needed, length};
  return Arc{{from.x(), from.y(), problem_.from.pose.theta}, std::copysign(K, e), d};
}

double SectionProgram::cost(const double* x, double* grad) const {
  if (grad) std::fill(grad, grad + variables_, 0.0);
  const Curve cv = curve(x);
  const double T = cv.T;
  const double V = problem_.limits.v_max, W = problem_.limits.w_max, A = problem_.limits.a_max;
  const int K = static_cast<int>(cost_samples_.size());
  const int p = basis_.degree();
  double wp = 1.0, we = 0.0;
  if (problem_.cost == PlannerCost::energy) {
    wp = 0.2;  // a little progress: standing still would cost the least energy
    we = 1.0;
  } else if (problem_.cost == PlannerCost::mixed) {
    wp = 1.0 - params_.mix;
    we = params_.mix;
  }
  double J = 0.0;
  // Adds the gradient of a term through z^(d) at sample b (g: its partial) to grad.
  const auto chain = [&](const BasisSample& b, int d, const Vector2d& g) {
    for (int j = 0; j <= p; ++j) {
      const double c = b.value[static_cast<std::size_t>(d)][static_cast<std::size_t>(j)] * cv.inv[d];
      const Point& pt = points_[static_cast<std::size_t>(b.first + j)];
      if (pt.var >= 0) {
        grad[pt.var] += c * g.x();
        grad[pt.var + 1] += c * g.y();
      } else if (final_) {
        grad[duration_var_] += c * g.dot(pt.per_duration);
      }
    }
  };
  if (final_) {
    // Minimum time: (T / T_p)^2 (seed: (tau_k + dT)^2, the same minimiser).
    const double r = T / problem_.horizon;
    J += r * r;
    if (grad) grad[duration_var_] += 2.0 * r / problem_.horizon;
  } else {
    // Progress: |z(tau + T_p) - aim|^2 / (v_max T_p)^2, z(tau + T_p) being the last control point.
    const double scale = 1.0 / (V * problem_.horizon * V * problem_.horizon);
    const Vector2d e = cv.P[static_cast<std::size_t>(cv.n - 1)] - target_;
    J += wp * e.squaredNorm() * scale;
    const Point& last = points_[static_cast<std::size_t>(cv.n - 1)];
    if (grad && last.var >= 0) {
      grad[last.var] += wp * 2.0 * e.x() * scale;
      grad[last.var + 1] += wp * 2.0 * e.y() * scale;
    }
  }
  if (!final_ && std::find(soft_.begin(), soft_.end(), true) != soft_.end()) {
    // The separation as a penalty: (what is missing of it / 5 cm)^2, averaged over the samples.
    constexpr double kSoftScale = 0.05;  // m
    for (std::size_t k = 0; k < cost_samples_.size(); ++k) {
      const BasisSample& bs = cost_samples_[k];
      const Vector2d z = derivative_at(cv, bs, 0);
      const double t = problem_.start + bs.s * T;
      for (std::size_t i = 0; i < problem_.neighbours.size(); ++i) {
        if (!soft_[i]) continue;
        const Vector2d delta = z - flat_at(problem_.neighbours[i].trajectory, t).z;
        const double dist = std::max(delta.norm(), 1e-9);
        const double missing = separation(i, bs.s) - dist;
        if (missing <= 0.0) continue;
        J += (missing / kSoftScale) * (missing / kSoftScale) / K;
        if (grad) chain(bs, 0, Vector2d(-2.0 * missing / (kSoftScale * kSoftScale * K) * delta / dist));
      }
    }
  }
  const double eps = 0.05 * V * 0.05 * V;  // keeps w^2 = (z' x z'')^2 / |z'|^4 finite at rest
  const double ws = params_.smoothness / K;
  for (const BasisSample& bs : cost_samples_) {
    Vector2d a = Vector2d::Zero(), b = Vector2d::Zero();
    for (int j = 0; j <= p; ++j) {
      a += bs.value[1][static_cast<std::size_t>(j)] * cv.P[static_cast<std::size_t>(bs.first + j)];
      b += bs.value[2][static_cast<std::size_t>(j)] * cv.P[static_cast<std::size_t>(bs.first + j)];
    }
    a *= cv.inv[1];
    b *= cv.inv[2];
    // Smoothness: |z''|^2 / a_max^2, averaged.
    J += ws * b.squaredNorm() / (A * A);
    if (grad) {
      const Vector2d db = ws * 2.0 * b / (A * A);
      chain(bs, 2, db);
      if (final_) grad[duration_var_] += db.dot(-2.0 * b / T);
    }
    if (we > 0.0) {
      // Energy: |z'|^2 / v_max^2 + c w^2 / w_max^2, averaged; w^2 ~ q^2 / (|z'|^2 + eps)^2.
      const double m = a.squaredNorm(), q = cross(a, b), den = (m + eps) * (m + eps);
      const double c = params_.energy_turn_weight / (W * W);
      J += we / K * (m / (V * V) + c * q * q / den);
      if (grad) {
        const Vector2d da =
            we / K * (2.0 * a / (V * V) + c * (2.0 * q * perp_a(b) / den - 4.0 * q * q * a / (den * (m + eps))));
        const Vector2d db = we / K * c * 2.0 * q * perp_b(a) / den;
        chain(bs, 1, da);
        chain(bs, 2, db);
        if (final_) grad[duration_var_] += da.dot(-a / T) + db.dot(-2.0 * b / T);
      }
    }
  }
  return J;
}

void SectionProgram::sample_rows(const Curve& cv, const BasisSample& bs, double margin, double* out,
                                 double* jac, const FlatOutput* others, const char* keep) const {
  const int p = basis_.degree();
  Vector2d Z[4];
  for (int d = 0; d < 4; ++d) Z[d] = derivative_at(cv, bs, d);
  int row = 0, slot = 0;
  // Whether the next row is screened out (it is skipped, not computed).
  const auto skipped = [&] { return keep && !keep[slot]; };
  const auto emit = [&](const Row& r) {
    if (skipped()) {
      ++slot;
      return;
    }
    ++slot;
    out[row] = r.g;
    if (jac) {
      double* J = jac + static_cast<std::ptrdiff_t>(row) * variables_;
      std::fill(J, J + variables_, 0.0);
      double dT = r.dT;
      for (int d = 0; d < 4; ++d) {
        if (r.dz[d].isZero(0.0)) continue;
        for (int j = 0; j <= p; ++j) {
          const double c = bs.value[static_cast<std::size_t>(d)][static_cast<std::size_t>(j)] * cv.inv[d];
          const Point& pt = points_[static_cast<std::size_t>(bs.first + j)];
          if (pt.var >= 0) {
            J[pt.var] += c * r.dz[d].x();
            J[pt.var + 1] += c * r.dz[d].y();
          } else if (final_) {
            dT += c * r.dz[d].dot(pt.per_duration);
          }
        }
        if (final_) dT += -d / cv.T * r.dz[d].dot(Z[d]);  // through T^-d
      }
      if (final_) J[duration_var_] += dT;
    }
    ++row;
  };
  const double tight = 1.0 - margin;
  const double V = tight * problem_.limits.v_max, W = tight * problem_.limits.w_max,
               A = tight * problem_.limits.a_max, D = tight * problem_.limits.dw_max;
  const double V2 = V * V;
  const Vector2d &z = Z[0], &a = Z[1], &b = Z[2], &c = Z[3];
  const double m = a.squaredNorm(), q = cross(a, b), u = a.dot(b), r = cross(a, c);
  const double G = m + kRateEps * V2;
  Row row_v;  // |v| <= v_max, as |z'|^2 <= v_max^2
  row_v.g = (m - V2) / V2;
  row_v.dz[1] = 2.0 * a / V2;
  emit(row_v);
  // The rate limits with no division by the speed, each divided by a positive normaliser (the
  // quotient has the sign of |rate| - limit): with G = m + eps,
  //   |w| <= w_max:   (|q| - w_max m) / (w_max G)                   (w = q / m)
  //   |v'| <= a_max:  (|u| - a_max m^(1/2)) / (a_max G^(1/2))       (v' = u / m^(1/2))
  //   |w'| <= dw_max: (|N| - dw_max m^2) / (dw_max V G^(3/2)),  N = r m - 2 q u   (w' = N / m^2)
  // where m = |z'|^2, q = z' x z'', u = z'.z'', r = z' x z'''. The first two are
  // |rate| / limit - 1 at speed, so the tolerance means the same down to about 1 % of v_max;
  // the third is that times |z'| / V, which keeps it bounded as the speed goes to zero. They
  // used to be the squares' quotients, (q^2 - w_max^2 m^2) / (w_max^2 G^2) and so on: where a
  // trial step of the solver nearly stopped the section, those reached 1e5 (the w' one as 1/m^2),
  // and SLSQP's line search and Hessian update stalled on them; the planned step's evaluations
  // at p90 went from about 170 to 70 (docs/PERFORMANCE.md). The kinks of |.| lie where the row
  // holds strictly.
  const double sign_q = q < 0.0 ? -1.0 : 1.0, sign_u = u < 0.0 ? -1.0 : 1.0;
  const double root_G = std::sqrt(G), root_m = std::sqrt(m);
  {
    const double F = sign_q * q - W * m, H = W * G;
    const Vector2d Fa = sign_q * perp_a(b) - 2.0 * W * a, Fb = sign_q * perp_b(a);
    const Vector2d Ha = 2.0 * W * a;
    Row w;
    w.g = F / H;
    w.dz[1] = (Fa * H - F * Ha) / (H * H);
    w.dz[2] = Fb / H;
    emit(w);
  }
  {
    const double F = sign_u * u - A * root_m, H = A * root_G;
    const Vector2d Fa = sign_u * b - (root_m > 0.0 ? Vector2d(A / root_m * a) : Vector2d::Zero()), Fb = sign_u * a;
    const Vector2d Ha = A / root_G * a;
    Row dv;
    dv.g = F / H;
    dv.dz[1] = (Fa * H - F * Ha) / (H * H);
    dv.dz[2] = Fb / H;
    emit(dv);
  }
  {
    const double N = r * m - 2.0 * q * u;
    const double sign_N = N < 0.0 ? -1.0 : 1.0;
    const Vector2d dNa = m * perp_a(c) + 2.0 * r * a - 2.0 * u * perp_a(b) - 2.0 * q * b;
    const Vector2d dNb = -2.0 * u * perp_b(a) - 2.0 * q * a;
    const Vector2d dNc = m * perp_b(a);
    const double F = sign_N * N - D * m * m, H = D * V * G * root_G;
    const Vector2d Fa = sign_N * dNa - 4.0 * D * m * a;
    const Vector2d Ha = 3.0 * D * V * root_G * a;
    Row dw;
    dw.g = F / H;
    dw.dz[1] = (Fa * H - F * Ha) / (H * H);
    dw.dz[2] = sign_N * dNb / H;
    dw.dz[3] = sign_N * dNc / H;
    emit(dw);
  }
  if (problem_.max_curvature) curvature_rows(a, b, tight * *problem_.max_curvature, G, emit);
  // Clearance from obstacles and walls, in metres.
  const double R = problem_.radius + params_.safety_margin;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    if (skipped()) {
      ++slot;
      continue;
    }
    const Distance dist = std::visit([&](const auto& s) { return signed_distance_with_gradient(z, s); },
                                     problem_.obstacles[static_cast<std::size_t>(obstacles_[i])]);
    Row g;
    g.g = clearances_[i] + (R - clearances_[i]) * bs.s - dist.value;
    g.dz[0] = -dist.gradient;
    emit(g);
  }
  if (problem_.bounds) {
    const auto& [lo, hi] = *problem_.bounds;
    double C[4];
    for (int k = 0; k < 4; ++k) C[k] = wall_clearances_[static_cast<std::size_t>(k)] + (R - wall_clearances_[static_cast<std::size_t>(k)]) * bs.s;
    const double values[4] = {lo.x() + C[0] - z.x(), z.x() - (hi.x() - C[1]), lo.y() + C[2] - z.y(), z.y() - (hi.y() - C[3])};
    const Vector2d normals[4] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
    for (int k = 0; k < 4; ++k) {
      if (!walls_[static_cast<std::size_t>(k)]) continue;
      Row g;
      g.g = values[k];
      g.dz[0] = normals[k];
      emit(g);
    }
  }
  // Against sections that move with time: a neighbour's, or the robot's own intuitive one.
  const double t = problem_.start + bs.s * cv.T;
  const auto against = [&](const Section& other, const FlatOutput* known, double limit, bool keep_away) {
    if (skipped()) {
      ++slot;
      return;
    }
    const FlatOutput f = known ? *known : flat_at(other, t);
    const Vector2d delta = z - f.z;
    const double dist = std::max(delta.norm(), 1e-9);
    const Vector2d dir = delta / dist;
    const double dT = -dir.dot(f.dz) * bs.s;  // d|z - zhat|/dT through zhat(t), t = tau + s T
    Row g;
    g.g = keep_away ? limit - dist : dist - limit;
    g.dz[0] = keep_away ? Vector2d(-dir) : dir;
    g.dT = keep_away ? -dT : dT;
    emit(g);
  };
  for (std::size_t i = 0; i < problem_.neighbours.size(); ++i) {
    const PlannedNeighbour& nb = problem_.neighbours[i];
    const FlatOutput* known = others ? others + i : nullptr;
    if (avoid_[i]) against(nb.trajectory, known, separation(i, bs.s), true);
    if (connect_[i]) against(nb.trajectory, known, problem_.comm_range - params_.neighbour_margin, false);
  }
  if (problem_.intuitive && !deviation_on_points_)
    against(*problem_.intuitive, others ? others + problem_.neighbours.size() : nullptr, params_.max_deviation, false);
}

void SectionProgram::extra_rows(const Curve& cv, double* out, double* jac) const {
  int row = 0;
  const auto emit = [&](double g, const auto& fill) {
    out[row] = g;
    if (jac) {
      double* J = jac + static_cast<std::ptrdiff_t>(row) * variables_;
      std::fill(J, J + variables_, 0.0);
      fill(J);
    }
    ++row;
  };
  const int p = basis_.degree();
  if (at_rest_) {
    // Starting from rest, it sets off forward along its heading: h . z''(0) >= 0; and
    // |v'(0)| = |z''(0)| <= a_max (the sampled form is silent at rest).
    const Vector2d& h = heading_;
    const Vector2d b0 = derivative_at(cv, at_start_, 2);
    const double A = problem_.limits.a_max;
    const std::pair<double, Vector2d> rows[2] = {{-h.dot(b0) / A, Vector2d(-h / A)},
                                                 {(b0.squaredNorm() - A * A) / (A * A), Vector2d(2.0 * b0 / (A * A))}};
    for (const auto& [g, gb] : rows) {
      emit(g, [&](double* J) {
        chain_at(cv, at_start_, 2, gb, J);
        if (final_) J[duration_var_] += gb.dot(-2.0 * b0 / cv.T);  // P0 and P1 do not move from rest
      });
    }
  }
  if (!departure_.empty()) {
    // Within the cone: (c (sqrt(|z'|^2 + d^2) - d) - h . z') / v_max <= 0, c = cos(w_max t), d
    // a small speed that keeps the row smooth at rest (where it is 0).
    const Vector2d& h = heading_;
    const double V = problem_.limits.v_max, d = 1e-3 * V;
    for (const auto& [k, c] : departure_) {
      const Vector2d a = derivative_at(cv, samples_[k], 1);
      const double root = std::sqrt(a.squaredNorm() + d * d);
      const Vector2d ga = (c * a / root - h) / V;
      emit((c * (root - d) - h.dot(a)) / V, [&](double* J) { chain_at(cv, samples_[k], 1, ga, J); });
    }
  }
  if (goal_heading_) {
    // It arrives along the goal heading: the last free control point behind the goal.
    const Vector2d hf(std::cos(*problem_.goal_heading), std::sin(*problem_.goal_heading));
    const int i = cv.n - (cv.n >= 7 ? 3 : 2) - 1;
    const Point& pt = points_[static_cast<std::size_t>(i)];
    const Vector2d e = *problem_.goal - cv.P[static_cast<std::size_t>(i)];
    emit(-hf.dot(e) / kHeadingScale, [&](double* J) {
      J[pt.var] += hf.x() / kHeadingScale;
      J[pt.var + 1] += hf.y() / kHeadingScale;
    });
  }
  // |v| <= v_max everywhere, not only at the samples: z' is a B-spline of degree p - 1 whose
  // control points are Q_i = c_i (P_{i+1} - P_i) / T, c_i = p / (u_{i+p+1} - u_{i+1}), and it
  // stays in their convex hull (The NURBS Book, eq. 3.8), so |Q_i| <= v_max suffices:
  // c_i^2 |P_{i+1} - P_i|^2 / (v_max T)^2 - 1 <= 0. (The time cost drives at the limit, and
  // between the samples the speed would bulge over it.)
  const int n = cv.n;
  const double V = problem_.limits.v_max;
  for (int i = 0; i + 1 < n; ++i) {
    const double ci = p / (knot(i + p + 1, n, p) - knot(i + 1, n, p));
    const double k = ci * ci / (V * V * cv.T * cv.T);
    const Vector2d e = cv.P[static_cast<std::size_t>(i + 1)] - cv.P[static_cast<std::size_t>(i)];
    emit(k * e.squaredNorm() - 1.0, [&](double* J) {
      const Point& a = points_[static_cast<std::size_t>(i)];
      const Point& b = points_[static_cast<std::size_t>(i + 1)];
      if (b.var >= 0) {
        J[b.var] += 2.0 * k * e.x();
        J[b.var + 1] += 2.0 * k * e.y();
      }
      if (a.var >= 0) {
        J[a.var] -= 2.0 * k * e.x();
        J[a.var + 1] -= 2.0 * k * e.y();
      }
      if (final_) {
        const Vector2d de = (b.var >= 0 ? Vector2d::Zero() : b.per_duration) - (a.var >= 0 ? Vector2d::Zero() : a.per_duration);
        J[duration_var_] += -2.0 * k * e.squaredNorm() / cv.T + 2.0 * k * e.dot(de);
      }
    });
  }
  if (deviation_on_points_) {
    // |z - z_int| <= max_deviation everywhere: z - z_int is the B-spline of the differences of
    // the control points and stays in their convex hull (The NURBS Book, eq. 3.8), so
    // |P_i - Q_i|^2 / eps^2 - 1 <= 0 on the free points suffices (P0 and P1 are the same in
    // both, fixed by the start). A row per point on its two variables, rather than a row per
    // sample on all of them: SLSQP's subproblems are lighter, and the bound holds between samples.
    const double inv_eps2 = 1.0 / (params_.max_deviation * params_.max_deviation);
    for (int i = 0; i < n; ++i) {
      const Point& pt = points_[static_cast<std::size_t>(i)];
      if (pt.var < 0) continue;
      const Vector2d e = cv.P[static_cast<std::size_t>(i)] - problem_.intuitive->points[static_cast<std::size_t>(i)];
      emit(inv_eps2 * e.squaredNorm() - 1.0, [&](double* J) {
        J[pt.var] += 2.0 * inv_eps2 * e.x();
        J[pt.var + 1] += 2.0 * inv_eps2 * e.y();
      });
    }
  }
}

void SectionProgram::inequality(const double* x, double* out, double* jac) const {
  const Curve cv = curve(x);
  const std::size_t per = static_cast<std::size_t>(per_sample_);
  for (std::size_t k = 0; k < samples_.size(); ++k) {
    const std::ptrdiff_t first = first_row_[k];
    // At the start the state is given (continuity): the limits there are the true ones.
    const double margin = samples_[k].s > 0.0 ? params_.sample_margin : 0.0;
    const FlatOutput* others = final_ ? nullptr : others_.data() + k * (problem_.neighbours.size() + 1);
    sample_rows(cv, samples_[k], margin, out + first, jac ? jac + first * variables_ : nullptr, others,
                keep_.data() + k * per);
  }
  const std::ptrdiff_t first = sample_rows_;
  extra_rows(cv, out + first, jac ? jac + first * variables_ : nullptr);
}

void SectionProgram::equality(const double* x, double* out, double* jac) const {
  // Continuity of the turn rate at the start (position, heading and speed are in P0 and P1):
  // z'(0) x z''(0) = w0 |z'(0)|^2; from rest, of the heading: h x z''(0) = 0.
  const Curve cv = curve(x);
  const int p = basis_.degree();
  const double T = cv.T;
  const Vector2d a0 = derivative_at(cv, at_start_, 1), b0 = derivative_at(cv, at_start_, 2);
  const double V = problem_.limits.v_max, W = problem_.limits.w_max, A = problem_.limits.a_max;
  const Vector2d& h = heading_;
  Vector2d gb;
  double dT = 0.0;
  if (at_rest_) {
    out[0] = cross(h, b0) / A;
    gb = perp_b(h) / A;
    dT = gb.dot(-2.0 * b0 / T);
  } else {
    const double w0 = std::clamp(problem_.from.twist.w, -W, W);
    const double scale = V * V * W;
    out[0] = (cross(a0, b0) - w0 * a0.squaredNorm()) / scale;
    gb = perp_b(a0) / scale;
    // a0 = v0 h exactly, whatever T (P1 moves with T in a final section): only b0 varies.
    dT = gb.dot(-2.0 * b0 / T);
    if (final_) {
      for (int j = 0; j <= p; ++j) {
        const Point& pt = points_[static_cast<std::size_t>(j)];
        if (pt.var < 0) dT += gb.dot(at_start_.value[2][static_cast<std::size_t>(j)] * cv.inv[2] * pt.per_duration);
      }
    }
  }
  if (jac) {
    std::fill(jac, jac + variables_, 0.0);
    chain_at(cv, at_start_, 2, gb, jac);
    if (final_) jac[duration_var_] += dT;
  }
  if (goal_heading_) {
    // Arriving along the goal heading: h_f x (goal - P_last free) = 0.
    const Vector2d hf(std::cos(*problem_.goal_heading), std::sin(*problem_.goal_heading));
    const int i = cv.n - (cv.n >= 7 ? 3 : 2) - 1;
    const Point& pt = points_[static_cast<std::size_t>(i)];
    out[1] = cross(hf, *problem_.goal - cv.P[static_cast<std::size_t>(i)]) / kHeadingScale;
    if (jac) {
      double* J = jac + variables_;
      std::fill(J, J + variables_, 0.0);
      const Vector2d g = -perp_b(hf) / kHeadingScale;  // d(hf x (goal - P))/dP
      J[pt.var] += g.x();
      J[pt.var + 1] += g.y();
    }
  }
  if (straight_start_) {
    const int row = 1 + (goal_heading_ ? 1 : 0);
    straight_start(cv, out + row, jac ? jac + row * variables_ : nullptr);
  }
}

void SectionProgram::straight_start(const Curve& cv, double* out, double* jac) const {
  // From rest z' ~ z'' t + z''' t^2 / 2, so a car's curvature (z' x z'') / |z'|^3 ~
  // (z'' x z''') / (2 |z''|^3 t) has no bound near the start unless z''' is along z'', itself
  // along the heading h: h x z'''(0) = 0, in units of a_max w_max. (With cubic splines the
  // first span is then straight: the car steers once it rolls.)
  const Vector2d c0 = derivative_at(cv, at_start_, 3);
  const Vector2d& h = heading_;
  const double scale = problem_.limits.a_max * problem_.limits.w_max;
  out[0] = cross(h, c0) / scale;
  if (!jac) return;
  std::fill(jac, jac + variables_, 0.0);
  const Vector2d gc = perp_b(h) / scale;
  chain_at(cv, at_start_, 3, gc, jac);
  // Through T^-3 only: from rest no fixed control point moves with the duration.
  if (final_) jac[duration_var_] += gc.dot(-3.0 * c0 / cv.T);
}

Vector2d SectionProgram::derivative_at(const Curve& cv, const BasisSample& b, int d) const {
  // z^(d)(s) = T^-d sum_j B_j^(d)(s) P_j (only degree + 1 basis functions from b.first are not 0).
  Vector2d z = Vector2d::Zero();
  for (int j = 0; j <= basis_.degree(); ++j)
    z += b.value[static_cast<std::size_t>(d)][static_cast<std::size_t>(j)] * cv.P[static_cast<std::size_t>(b.first + j)];
  return z * cv.inv[d];
}

void SectionProgram::chain_at(const Curve& cv, const BasisSample& b, int d, const Vector2d& g, double* jac) const {
  // z^(d)(s) = T^-d sum_j B_j^(d)(s) P_j: each free control point's columns get that share of g.
  for (int j = 0; j <= basis_.degree(); ++j) {
    const Point& pt = points_[static_cast<std::size_t>(b.first + j)];
    if (pt.var < 0) continue;
    const double c = b.value[static_cast<std::size_t>(d)][static_cast<std::size_t>(j)] * cv.inv[d];
    jac[pt.var] += c * g.x();
    jac[pt.var + 1] += c * g.y();
  }
}

void SectionProgram::rows_at(const double* x, const BasisSample& at, double* out, bool with_margin) const {
  sample_rows(curve(x), at, with_margin && at.s > 0.0 ? params_.sample_margin : 0.0, out, nullptr);
}

std::vector<double> SectionProgram::violation_at(const double* x, std::span<const BasisSample> sampling) const {
  const Curve cv = curve(x);
  std::vector<double> rows(static_cast<std::size_t>(per_sample_));
  std::vector<double> worst;
  worst.reserve(sampling.size());
  for (const BasisSample& bs : sampling) {
    sample_rows(cv, bs, 0.0, rows.data(), nullptr);
    double w = 0.0;
    for (double v : rows) w = std::max(w, std::isfinite(v) ? v : std::numeric_limits<double>::infinity());
    worst.push_back(w);
  }
  return worst;
}

double SectionProgram::worst_violation(const double* x, std::span<const BasisSample> sampling) const {
  double worst = 0.0;
  for (double v : violation_at(x, sampling)) worst = std::max(worst, v);
  const Curve cv = curve(x);
  // No cusp: where z' passes through zero the rate rows hold trivially, but the
  // heading jumps. Between neighbouring points the heading may turn by w_max dt at most (with
  // some slack for the chord), once the speed is measurable at both.
  Vector2d previous = Vector2d::Zero();
  double previous_s = 0.0;
  for (const BasisSample& bs : sampling) {
    const Vector2d a = derivative_at(cv, bs, 1);
    if (a.norm() < kRestSpeed) {
      previous.setZero();
      continue;
    }
    if (!previous.isZero(0.0)) {
      const double turn = std::abs(std::atan2(cross(previous, a), previous.dot(a)));
      const double allowed = 1.5 * problem_.limits.w_max * (bs.s - previous_s) * cv.T + 0.05;
      worst = std::max(worst, (turn - allowed) / problem_.limits.w_max);
    }
    previous = a;
    previous_s = bs.s;
  }
  std::vector<double> extra(static_cast<std::size_t>(extra_rows_));
  extra_rows(cv, extra.data(), nullptr);
  for (double v : extra) worst = std::max(worst, std::isfinite(v) ? v : std::numeric_limits<double>::infinity());
  double eq[3] = {0.0, 0.0, 0.0};
  equality(x, eq, nullptr);
  for (int i = 0; i < equalities(); ++i) worst = std::max(worst, std::isfinite(eq[i]) ? std::abs(eq[i]) : std::numeric_limits<double>::infinity());
  return worst;
}

std::string SectionProgram::row_name(int row) const {
  static constexpr const char* kRates[] = {"speed", "turn rate", "acceleration", "turn acceleration"};
  if (row < 4) return kRates[row];
  row -= 4;
  if (problem_.max_curvature) {
    if (row < 2) return "curvature";
    row -= 2;
  }
  if (row < static_cast<int>(obstacles_.size())) return "clearance from an obstacle";
  row -= static_cast<int>(obstacles_.size());
  const int walls = static_cast<int>(std::count(walls_.begin(), walls_.end(), true));
  if (row < walls) return "clearance from a wall";
  row -= walls;
  for (std::size_t i = 0; i < problem_.neighbours.size(); ++i) {
    if (avoid_[i] && row-- == 0) return "separation from a neighbour";
    if (connect_[i] && row-- == 0) return "radio range of a neighbour";
  }
  return "deviation from the intuitive section";
}

std::string SectionProgram::worst_constraint(const double* x, std::span<const BasisSample> sampling) const {
  const Curve cv = curve(x);
  double worst = -std::numeric_limits<double>::infinity();
  std::string what;
  const auto consider = [&](double v, const auto& name) {
    if (!std::isfinite(v)) v = std::numeric_limits<double>::infinity();
    if (v > worst) {
      worst = v;
      what = name();
    }
  };
  std::vector<double> rows(static_cast<std::size_t>(per_sample_));
  for (const BasisSample& bs : sampling) {
    sample_rows(cv, bs, 0.0, rows.data(), nullptr);
    for (int k = 0; k < per_sample_; ++k)
      consider(rows[static_cast<std::size_t>(k)], [&] {
        char at[32];
        std::snprintf(at, sizeof at, " at %.2f s", bs.s * cv.T);
        return row_name(k) + at;
      });
  }
  std::vector<double> extra(static_cast<std::size_t>(extra_rows_));
  extra_rows(cv, extra.data(), nullptr);
  // In the order extra_rows() writes them.
  std::size_t k = 0;
  if (at_rest_) {
    consider(extra[k++], [] { return std::string("setting off forward from rest"); });
    consider(extra[k++], [] { return std::string("acceleration from rest"); });
  }
  for (std::size_t i = 0; i < departure_.size(); ++i)
    consider(extra[k++], [] { return std::string("heading reachable from the start"); });
  if (goal_heading_) consider(extra[k++], [] { return std::string("arriving along the goal heading"); });
  for (int i = 0; i + 1 < cv.n; ++i) consider(extra[k++], [] { return std::string("speed between the samples"); });
  for (; k < extra.size(); ++k) consider(extra[k], [] { return std::string("deviation from the intuitive section"); });
  double eq[3] = {0.0, 0.0, 0.0};
  equality(x, eq, nullptr);
  consider(std::abs(eq[0]), [] { return std::string("turn-rate continuity at the start"); });
  if (goal_heading_) consider(std::abs(eq[1]), [] { return std::string("goal heading"); });
  if (straight_start_) consider(std::abs(eq[goal_heading_ ? 2 : 1]), [] { return std::string("straight start"); });
  // The cusp check of worst_violation() has no row of its own.
  if (worst_violation(x, sampling) > worst + 1e-12) return "a cusp (the heading turning faster than w_max)";
  return what;
}

Section SectionProgram::section(const double* x) const {
  const Curve cv = curve(x);
  Section s;
  s.kind = Section::Kind::spline;
  s.start = problem_.start;
  s.duration = cv.T;
  s.degree = basis_.degree();
  s.count = basis_.control_points();
  for (int i = 0; i < cv.n; ++i) s.points[static_cast<std::size_t>(i)] = cv.P[static_cast<std::size_t>(i)];
  s.rests_at_end = final_;
  return s;
}

}  // namespace robocoop::behaviours
