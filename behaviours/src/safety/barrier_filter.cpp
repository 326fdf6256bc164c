#include "robocoop/behaviours/safety/barrier_filter.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "robocoop/behaviours/safety/halfplane_qp.hpp"

namespace robocoop::behaviours {

namespace {

// Rows beyond this many are not kept (the nearest are, by what they leave to spare).
constexpr std::size_t kMaxRows = 48;
// Commands closer than this (m/s, rad/s) are the same.
constexpr double kSame = 1e-9;

struct Row {
  HalfPlane h;
  double spare = 0.0;  // s, for choosing what binds
  const char* kind = "";
  int id = -1;
};

// The rows of the programme, in the robot frame u = (v, l w).
class Rows {
 public:
  Rows(const SafetyProblem& p, const BarrierParams& q)
      : q_(q),
        heading_(std::cos(p.pose.theta), std::sin(p.pose.theta)),
        normal_(-heading_.y(), heading_.x()) {
    point_ = Eigen::Vector2d(p.pose.x, p.pose.y) + q.lookahead * heading_;
    // The point's velocity now (the last command's), and where it takes the point over the
    // latency: what is to spare is measured from there.
    velocity_ = p.previous.v * heading_ + q.lookahead * p.previous.w * normal_;
    drift_ = velocity_ * q.latency;
    a_ = std::max(0.0, q.braking) * p.limits.a_max;
    a_max_ = std::max(a_, p.limits.a_max);
    dw_ = std::max(1e-6, p.limits.dw_max);
    // What one period can reach, for how far the robot may turn while it brakes.
    const double dt = std::max(0.0, p.control_dt);
    dt_ = dt;
    v0_ = p.previous.v;
    w0_ = p.previous.w;
    speed_reach_ = std::min(p.limits.v_max, std::abs(p.previous.v) + p.limits.a_max * dt);
    w_reach_ = std::min(p.limits.w_max, std::abs(p.previous.w) + p.limits.dw_max * dt);
    point_speed_ = p.limits.v_max + q.lookahead * p.limits.w_max;
    own_ = p.radius + q.lookahead + q.margin + p.position_error;
  }

  // g . p' >= c, g a unit vector in the world frame. A row that holds at every speed the point
  // can have cannot bind and is left out; when the rows are many, those with the least to
  // spare are kept.
  void add(const Eigen::Vector2d& g, double c, double spare, const char* kind, int id) {
    // g . p' = u1 g . h + u2 g . h_perp, with u = (v, l w).
    add_row({Eigen::Vector2d(g.dot(heading_), g.dot(normal_)), c}, spare, kind, id);
  }
  // A row already in the robot's frame, a . u >= b, |a| <= 1.
  void add_row(const HalfPlane& h, double spare, const char* kind, int id) {
    if (h.b <= -point_speed_) return;
    const Row row{h, spare, kind, id};
    if (count_ < kMaxRows) {
      rows_[count_++] = row;
      return;
    }
    Row* loosest = std::max_element(rows_.begin(), rows_.end(),
                                    [](const Row& a, const Row& b) { return a.spare < b.spare; });
    if (row.spare < loosest->spare) *loosest = row;
  }

  // A body that brakes: its heading, its speed along it (signed) and its turn rate.
  struct Mover {
    Eigen::Vector2d heading = Eigen::Vector2d::UnitX();
    double v = 0.0;
    double w = 0.0;
  };

  // A thing at distance `d` of the point along `g` (from the thing to the point), whose own
  // part of the safe distance is `other`, whose nearest point moves at `moving` and which, if
  // it is a body, brakes as `body` (up to `speed_error` faster than it said). `half`: it takes
  // its half (a reciprocal neighbour), else it is all this robot's to avoid. Two rows, in the
  // distance to spare s = d - D:
  //   distance  the pair's rate g . (u_i - u_j) >= -gamma s, shared as ORCA shares it: each
  //             takes half of the change from the rates they have now, g . u_i >= (-gamma s +
  //             g . (v_i + v_j)) / 2 (a robot behind one that draws away is not held as if it
  //             came head on);
  //   braking   h = s - T_i - T_j >= 0, T the way each body makes toward the other while it
  //             brakes to rest along its path (braking_way()). h stays what it is while both
  //             brake, so braking is always left. Each robot keeps its own T within half of
  //             the slack, T_i <= (s + T_i now - T_j now) / 2 (all of it, s - T_j, for an
  //             obstacle, a wall, a neighbour gone silent): a bound on its speed forward and
  //             backward, v <= sqrt(2 a T / c), c the cosine in braking_way().
  void thing(const Eigen::Vector2d& g, double d, double other, const Eigen::Vector2d& moving,
             const std::optional<Mover>& body, double speed_error, bool half, const char* kind,
             int id) {
    const double spare = d + g.dot(drift_) - own_ - other;
    // The other may by now be up to `speed_error` faster toward this robot than it said, and
    // it reckons this robot's rate from a report as old: both count against the share.
    const double error = std::max(0.0, speed_error);
    add(g,
        half ? 0.5 * (-q_.gain * spare + g.dot(velocity_ + moving)) + error : -q_.gain * spare,
        spare, kind, id);
    if (a_ <= 0.0) return;
    // As the other side reckons it from this robot's report (its turn rate as it is now).
    const double mine = braking_way(heading_, v0_, w0_, -g);
    double theirs = 0.0;
    if (body) {
      // Its speed along its heading is anywhere within `error` of what it said: the worst
      // for this robot counts (one drawing away may have slowed, or be backing toward it).
      // The way is piecewise quadratic in the speed, zero at rest: its most is at an end of
      // the interval, or zero.
      theirs = std::max(braking_way(body->heading, body->v - error, body->w, g),
                        braking_way(body->heading, body->v + error, body->w, g));
      if (std::abs(body->v) <= error) theirs = std::max(theirs, 0.0);
    }
    const double budget = half ? 0.5 * (spare + mine - theirs) : spare - theirs;
    // Forward, then backward: the speed that keeps the way within the budget.
    for (const double side : {1.0, -1.0}) {
      // Within one period the turn rate may be anywhere in [w - dw dt, w + dw dt]: the side
      // that turns it toward the thing counts, unless the rate cannot change sign.
      const bool either = std::abs(w0_) <= dw_ * dt_;
      const double w = either ? w_reach_ : std::copysign(w_reach_, w0_);
      const double c = approach_cosine(side * heading_, speed_reach_, w, -g, either);
      if (c <= 0.0) continue;  // that way it draws away, however it turns meanwhile
      const double bound = budget > 0.0 ? std::sqrt(2.0 * a_ * budget / c) : 0.0;
      // side * u1 <= bound, as a row: -side u1 >= -bound.
      add_row({Eigen::Vector2d(-side, 0.0), -bound}, spare, kind, id);
    }
  }

  // How much of its braking path a body moving along `dir` at up to `speed`, turning at `w`
  // (signed, counter-clockwise) and bringing that down at dw_max as it brakes (or, `either`,
  // at up to |w| either way), makes toward `toward`: the cosine of the angle its path takes
  // off `toward` once it has turned as far as it will before it stops (negative: away).
  double approach_cosine(const Eigen::Vector2d& dir, double speed, double w, const Eigen::Vector2d& toward,
                         bool either = false) const {
    const double phi = std::acos(std::clamp(dir.dot(toward), -1.0, 1.0));
    const double stop = speed / a_;
    const double wa = std::abs(w);
    const double turn = wa <= dw_ * stop ? wa * wa / (2.0 * dw_) : wa * stop - 0.5 * dw_ * stop * stop;
    // Turning counter-clockwise brings `dir` toward `toward` when `toward` is on its left.
    const bool closer = either || (w > 0.0) == (dir.x() * toward.y() - dir.y() * toward.x() > 0.0);
    return std::cos(std::clamp(closer ? phi - turn : phi + turn, 0.0, std::numbers::pi));
  }
  // The way (signed: negative, the room given back) a body at speed v along `heading`, turning
  // at w, makes toward `toward` while braking to rest: its path, v^2 / 2a long at the
  // deceleration it is sure of, times approach_cosine(); drawing away, at least the room of its
  // hardest braking.
  double braking_way(const Eigen::Vector2d& heading, double v, double w, const Eigen::Vector2d& toward) const {
    const double speed = std::abs(v);
    if (speed < 1e-12) return 0.0;
    const Eigen::Vector2d dir = v >= 0.0 ? heading : Eigen::Vector2d(-heading);
    const double c = approach_cosine(dir, speed, w, toward);
    return speed * speed / (2.0 * (c > 0.0 ? a_ : a_max_)) * c;
  }

  const Eigen::Vector2d& point() const { return point_; }
  std::span<Row> all() { return {rows_.data(), count_}; }

 private:
  const BarrierParams& q_;
  Eigen::Vector2d heading_;
  Eigen::Vector2d normal_;
  Eigen::Vector2d point_;
  Eigen::Vector2d velocity_;
  Eigen::Vector2d drift_;
  double a_ = 0.0;      // the deceleration a robot is sure of, m/s^2
  double a_max_ = 0.0;  // the hardest it may brake
  double dw_ = 1.0;     // how fast it brings its turn rate down, rad/s^2
  double dt_ = 0.02;    // the control period
  double v0_ = 0.0, w0_ = 0.0;  // its speed and turn rate now (the last command's)
  double speed_reach_ = 0.0, w_reach_ = 0.0;  // the most |v| and |w| one period can reach
  double own_ = 0.0;
  double point_speed_ = 0.0;  // the fastest the point moves, m/s
  std::array<Row, kMaxRows> rows_;
  std::size_t count_ = 0;
};

// Beyond this distance of the point nothing can bind (Rows::add leaves out what cannot, this
// only saves the work): the braking row of a pair binds within twice both braking ways, a
// neighbour's up to three times as fast by its report's uncertainty, (1 + 9) v^2 / 2a; the
// distance row within 2 v / gamma; with the latency's drift, besides both bodies.
double reach_of(const SafetyProblem& p, const BarrierParams& q) {
  const double v = p.limits.v_max + q.lookahead * p.limits.w_max;
  const double a = std::max(1e-3, q.braking * p.limits.a_max);
  const double spare =
      std::max(5.0 * v * v / a, 2.0 * v / std::max(1e-3, q.gain)) + 2.0 * v * q.latency;
  return spare + 2.0 * (p.radius + q.lookahead) + q.margin + p.position_error + 1.0;
}

void add_obstacle(Rows& rows, const Obstacle& o, double reach, int index) {
  const Eigen::Vector2d& p = rows.point();
  if (const auto* poly = std::get_if<Polygon>(&o)) {
    // One row per edge within reach: in a polygon's concave corner each edge has its say.
    const std::size_t n = poly->vertices.size();
    const bool inside = contains(*poly, p);
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector2d& a = poly->vertices[k];
      const Eigen::Vector2d& b = poly->vertices[(k + 1) % n];
      const Eigen::Vector2d c = closest_on_segment(p, a, b);
      const Eigen::Vector2d away = p - c;
      const double d = away.norm();
      if (d > reach) continue;
      Eigen::Vector2d g;
      if (d > 1e-9) {
        g = inside ? Eigen::Vector2d(-away / d) : Eigen::Vector2d(away / d);
      } else {
        const Eigen::Vector2d e = (b - a).normalized();
        g = Eigen::Vector2d(e.y(), -e.x());  // on the edge: either normal, kept consistent
      }
      rows.thing(g, inside ? -d : d, 0.0, Eigen::Vector2d::Zero(), std::nullopt, 0.0, false, "obstacle", index);
    }
    return;
  }
  const Distance d = signed_distance_with_gradient(p, o);
  if (d.value > reach) return;
  rows.thing(d.gradient, d.value, 0.0, Eigen::Vector2d::Zero(), std::nullopt, 0.0, false, "obstacle", index);
}

}  // namespace

SafetyResult barrier_filter(const SafetyProblem& p, const BarrierParams& q) {
  SafetyResult out;
  const MotionLimits& lim = p.limits;
  const double dt = std::max(0.0, p.control_dt);
  const Twist previous =
      std::isfinite(p.previous.v) && std::isfinite(p.previous.w) ? p.previous : Twist{};
  // One period's reach from the last command, within the limits.
  const double v_lo = std::max(-lim.v_max, previous.v - lim.a_max * dt);
  const double v_hi = std::min(lim.v_max, previous.v + lim.a_max * dt);
  const double w_lo = std::max(-lim.w_max, previous.w - lim.dw_max * dt);
  const double w_hi = std::min(lim.w_max, previous.w + lim.dw_max * dt);
  // Braking as hard as the limits allow: what is left when nothing else is safe.
  const auto toward_zero = [](double x, double lo, double hi) {
    return std::clamp(0.0, lo, hi) == 0.0 ? 0.0 : (x > 0.0 ? lo : hi);
  };
  const Twist hardest{toward_zero(previous.v, v_lo, v_hi), toward_zero(previous.w, w_lo, w_hi)};
  const bool sane = std::isfinite(p.nominal.v) && std::isfinite(p.nominal.w) &&
                    std::isfinite(p.pose.x) && std::isfinite(p.pose.y) &&
                    std::isfinite(p.pose.theta) && q.lookahead > 0.0;
  const Twist wanted =
      sane ? Twist{std::clamp(p.nominal.v, v_lo, v_hi), std::clamp(p.nominal.w, w_lo, w_hi)}
           : hardest;
  if (!sane) {
    out.command = hardest;
    out.changed = out.stopped = true;
    return out;
  }

  Rows rows(p, q);
  const double reach = reach_of(p, q);
  const Eigen::Vector2d& at = rows.point();
  for (const SafetyNeighbour& n : p.neighbours) {
    if (!n.position.allFinite() || !std::isfinite(n.heading)) continue;
    const Eigen::Vector2d other =
        n.position + q.lookahead * Eigen::Vector2d(std::cos(n.heading), std::sin(n.heading));
    const Eigen::Vector2d away = at - other;
    const double d = away.norm();
    if (d > reach + n.radius + n.uncertainty) continue;
    const Eigen::Vector2d g =
        d > 1e-9 ? Eigen::Vector2d(away / d)
                 : Eigen::Vector2d(-std::cos(p.pose.theta), -std::sin(p.pose.theta));
    const double part = n.radius + q.lookahead + std::max(0.0, n.uncertainty);
    // The same braking deceleration is assumed of the neighbour as of this robot.
    // Its look-ahead point's velocity, from what it reported.
    const Eigen::Vector2d moving =
        n.velocity +
        q.lookahead * n.turn_rate * Eigen::Vector2d(-std::sin(n.heading), std::cos(n.heading));
    const Eigen::Vector2d heading(std::cos(n.heading), std::sin(n.heading));
    const double speed = n.velocity.dot(heading);
    rows.thing(g, d, part, moving, Rows::Mover{heading, speed, n.turn_rate}, n.speed_uncertainty,
               n.reciprocal, "neighbour", n.id);
  }
  for (std::size_t k = 0; k < p.obstacles.size(); ++k)
    add_obstacle(rows, p.obstacles[k], reach, static_cast<int>(k));
  if (p.bounds) {
    const auto& [lo, hi] = *p.bounds;
    const std::array<std::pair<Eigen::Vector2d, double>, 4> walls = {
        {{Eigen::Vector2d(1, 0), at.x() - lo.x()},
         {Eigen::Vector2d(-1, 0), hi.x() - at.x()},
         {Eigen::Vector2d(0, 1), at.y() - lo.y()},
         {Eigen::Vector2d(0, -1), hi.y() - at.y()}}};
    for (const auto& [g, d] : walls)
      if (d <= reach) rows.thing(g, d, 0.0, Eigen::Vector2d::Zero(), std::nullopt, 0.0, false, "walls", -1);
  }

  const std::span<Row> barrier = rows.all();
  out.rows = static_cast<int>(barrier.size());
  const Row* tightest = nullptr;
  for (const Row& r : barrier)
    if (!tightest || r.spare < tightest->spare) tightest = &r;
  if (tightest) {
    out.binding = tightest->kind;
    out.binding_id = tightest->id;
  }

  // The programme in u = (v, l w): the reach box, a car's cone, then the barrier rows.
  const double l = q.lookahead;
  std::array<HalfPlane, kMaxRows + 6> h;
  std::size_t m = 0;
  h[m++] = {{1, 0}, v_lo};
  h[m++] = {{-1, 0}, -v_hi};
  h[m++] = {{0, 1}, l * w_lo};
  h[m++] = {{0, -1}, -l * w_hi};
  if (p.max_curvature) {
    // |w| <= kappa |v|, on the side of the wanted speed: |u2| <= l kappa (+-u1).
    const double k = l * std::max(0.0, *p.max_curvature), s = wanted.v >= 0.0 ? 1.0 : -1.0;
    h[m++] = {{s * k, -1}, 0.0};
    h[m++] = {{s * k, 1}, 0.0};
  }
  for (const Row& r : barrier) h[m++] = r.h;
  const Eigen::Vector2d target(wanted.v, l * wanted.w);
  std::optional<Eigen::Vector2d> u = closest_in_halfplanes(target, {h.data(), m});
  if (!u) {
    // Already within some safe distance: not coming closer is enough, if that can be had.
    for (std::size_t k = m - barrier.size(); k < m; ++k) h[k].b = std::min(h[k].b, 0.0);
    u = closest_in_halfplanes(target, {h.data(), m});
  }
  if (!u) {
    out.command = hardest;
    out.changed = out.stopped = true;
    return out;
  }
  out.command = {std::clamp(u->x(), v_lo, v_hi), std::clamp(u->y() / l, w_lo, w_hi)};
  out.changed =
      std::abs(out.command.v - wanted.v) > kSame || std::abs(out.command.w - wanted.w) > kSame;
  return out;
}

}  // namespace robocoop::behaviours
