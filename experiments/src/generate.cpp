// Generated scenarios (docs/suite.md): each family is a geometry a user writes as a first
// scenario, drawn over realistic ranges; the file holds only what such a user writes.
#include "robocoop/experiments/generate.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "robocoop/behaviours/pose.hpp"
#include "robocoop/environment/geometry.hpp"
#include "robocoop/environment/random.hpp"
#include "robocoop/environment/world.hpp"

namespace robocoop::experiments {

namespace {

using Eigen::Vector2d;
using environment::Box;
using environment::Rng;
constexpr double kPi = std::numbers::pi;

constexpr std::array<std::string_view, 7> kFamilies = {
    "cross", "swap", "pass", "corridor", "clutter", "formation", "landmark"};

// The sensor noise levels of docs/localisation.md, which the landmark family scales by 0 to 3.
constexpr double kDocsAngleNoise = 0.002;     // rad, bearing and compass
constexpr double kDocsOdometryNoise = 0.005;  // relative

struct RobotDraft {
  std::string id;
  Vector2d start = Vector2d::Zero();
  double heading = 0.0;
  std::optional<Vector2d> goal;
  std::string leader;
  Vector2d offset = Vector2d::Zero();
};

struct LandmarkDraft {
  Vector2d position = Vector2d::Zero();
  double height = 0.0;
  double noise_scale = 0.0;  // times the docs' levels
};

// A scenario being drawn: what the file will say.
struct Draft {
  Box bounds;
  std::vector<environment::Obstacle> obstacles;
  double radius = 0.2, v_max = 0.5, w_max = 1.5;
  std::vector<RobotDraft> robots;
  std::optional<LandmarkDraft> landmark;
  std::string summary;  // one line on what was drawn, for the file's header
};

// A number as the file writes it: short, exact enough (0.1 mm, 0.1 mrad).
std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", x);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

std::string point(const Vector2d& p) {
  return "[" + num(p.x()) + ", " + num(p.y()) + "]";
}

// "R3", "O12": an id from a letter and a number (built up, not by operator+, which GCC 12
// warns about falsely here: -Wrestrict).
std::string numbered(char letter, std::size_t k) {
  std::string id(1, letter);
  id += std::to_string(k);
  return id;
}

double round_to(double x, double step) {
  return std::round(x / step) * step;
}

// The family's robot, drawn over the ranges of the issue: radius 0.15-0.4 m, v_max 0.3-1 m/s,
// w_max 0.8-3 rad/s (rounded as a user writes them).
void draw_robot(Rng& rng, Draft& d) {
  d.radius = round_to(rng.uniform(0.15, 0.4), 0.01);
  d.v_max = round_to(rng.uniform(0.3, 1.0), 0.05);
  d.w_max = round_to(rng.uniform(0.8, 3.0), 0.1);
}

// ---- geometry ------------------------------------------------------------------------------

double clearance(const Draft& d, const Vector2d& p) {
  double c = environment::distance_to_walls(p, d.bounds);
  for (const environment::Obstacle& o : d.obstacles)
    c = std::min(c, environment::signed_distance(p, o));
  return c;
}

double polygon_area(const environment::Polygon& p) {
  double a = 0.0;
  for (std::size_t i = 0; i < p.vertices.size(); ++i) {
    const Vector2d& u = p.vertices[i];
    const Vector2d& v = p.vertices[(i + 1) % p.vertices.size()];
    a += u.x() * v.y() - v.x() * u.y();
  }
  return 0.5 * std::abs(a);
}

double obstacle_area(const environment::Obstacle& o) {
  if (const auto* c = std::get_if<environment::Circle>(&o.shape))
    return kPi * c->radius * c->radius;
  return polygon_area(std::get<environment::Polygon>(o.shape));
}

// The distance between two shapes' boundaries, approximated from outside (0 when they touch or
// overlap): the smallest distance from points along one boundary to the other shape.
double gap_between(const environment::Obstacle& a, const environment::Obstacle& b) {
  std::vector<Vector2d> outline;
  if (const auto* c = std::get_if<environment::Circle>(&a.shape)) {
    for (int k = 0; k < 48; ++k) {
      const double t = 2.0 * kPi * k / 48.0;
      outline.push_back(c->center + c->radius * Vector2d(std::cos(t), std::sin(t)));
    }
  } else {
    const auto& v = std::get<environment::Polygon>(a.shape).vertices;
    for (std::size_t i = 0; i < v.size(); ++i)
      for (int k = 0; k < 12; ++k)
        outline.push_back(v[i] + (v[(i + 1) % v.size()] - v[i]) * (k / 12.0));
  }
  double g = std::numeric_limits<double>::infinity();
  for (const Vector2d& p : outline) g = std::min(g, environment::signed_distance(p, b));
  return std::max(0.0, g);
}

// A circle or a polygon (a rotated rectangle, or a star-shaped polygon of 3-6 vertices, simple
// by construction) of about `size` m across its half, centred at c.
environment::Obstacle random_shape(Rng& rng, const std::string& id, const Vector2d& c,
                                   double size) {
  const double kind = rng.uniform();
  if (kind < 0.4) return {id, environment::Circle{c, size}};
  environment::Polygon poly;
  if (kind < 0.7) {
    const double a = rng.uniform(0.0, kPi), hx = size * rng.uniform(0.6, 1.2),
                 hy = size * rng.uniform(0.3, 1.0);
    const Vector2d ex(std::cos(a), std::sin(a)), ey(-std::sin(a), std::cos(a));
    for (const auto& [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}})
      poly.vertices.push_back(c + sx * hx * ex + sy * hy * ey);
  } else {
    const int n = 3 + static_cast<int>(rng.below(4));
    const double phase = rng.uniform(0.0, 2.0 * kPi);
    for (int k = 0; k < n; ++k) {
      const double t = phase + 2.0 * kPi * (k + rng.uniform(-0.2, 0.2)) / n;
      poly.vertices.push_back(c +
                              size * rng.uniform(0.7, 1.15) * Vector2d(std::cos(t), std::sin(t)));
    }
  }
  for (Vector2d& v : poly.vertices) v = {round_to(v.x(), 0.001), round_to(v.y(), 0.001)};
  return {id, std::move(poly)};
}

// Whether obstacle `o` may join: clear of `keep` points by `keep_clear`, and from every other
// obstacle either overlapping it or leaving a gap a robot passes with room (no slits).
bool fits(const Draft& d, const environment::Obstacle& o, std::span<const Vector2d> keep,
          double keep_clear) {
  for (const Vector2d& p : keep)
    if (environment::signed_distance(p, o) < keep_clear) return false;
  const double slit = 2.0 * d.radius + 0.6;
  for (const environment::Obstacle& other : d.obstacles) {
    const double g = gap_between(o, other);
    if (g > 0.0 && g < slit) return false;
  }
  // Nor a slit against the walls.
  if (const auto* c = std::get_if<environment::Circle>(&o.shape)) {
    const double w = environment::distance_to_walls(c->center, d.bounds) - c->radius;
    if (w < slit) return false;
  } else {
    for (const Vector2d& v : std::get<environment::Polygon>(o.shape).vertices)
      if (environment::distance_to_walls(v, d.bounds) < slit) return false;
  }
  return true;
}

// Every goal reachable from its start for a disc of the robot's radius (plus a little), on a
// grid over the bounds: a breadth-first search through the cells clear of the obstacles.
class FreeGrid {
 public:
  FreeGrid(const Draft& d, double clearance_needed) : d_(d) {
    cell_ = std::clamp(d.radius / 2.0, 0.05, 0.2);
    const Vector2d size = d.bounds.max - d.bounds.min;
    nx_ = static_cast<int>(std::ceil(size.x() / cell_));
    ny_ = static_cast<int>(std::ceil(size.y() / cell_));
    free_.assign(static_cast<std::size_t>(nx_ * ny_), false);
    for (int j = 0; j < ny_; ++j)
      for (int i = 0; i < nx_; ++i)
        free_[index(i, j)] = clearance(d, centre(i, j)) >= clearance_needed;
  }

  bool connected(const Vector2d& a, const Vector2d& b) const {
    const auto from = nearest_free(a), to = nearest_free(b);
    if (!from || !to) return false;
    std::vector<char> seen(free_.size(), 0);
    std::deque<std::size_t> queue{*from};
    seen[*from] = 1;
    while (!queue.empty()) {
      const std::size_t k = queue.front();
      queue.pop_front();
      if (k == *to) return true;
      const int i = static_cast<int>(k % static_cast<std::size_t>(nx_)),
                j = static_cast<int>(k / static_cast<std::size_t>(nx_));
      for (const auto& [di, dj] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int u = i + di, v = j + dj;
        if (u < 0 || v < 0 || u >= nx_ || v >= ny_) continue;
        const std::size_t n = index(u, v);
        if (!free_[n] || seen[n]) continue;
        seen[n] = 1;
        queue.push_back(n);
      }
    }
    return false;
  }

 private:
  std::size_t index(int i, int j) const { return static_cast<std::size_t>(j * nx_ + i); }
  Vector2d centre(int i, int j) const {
    return d_.bounds.min + Vector2d((i + 0.5) * cell_, (j + 0.5) * cell_);
  }
  // The free cell nearest to p, within a cell or two (starts and goals are clear).
  std::optional<std::size_t> nearest_free(const Vector2d& p) const {
    const Vector2d q = (p - d_.bounds.min) / cell_;
    const int ci = static_cast<int>(std::floor(q.x())), cj = static_cast<int>(std::floor(q.y()));
    std::optional<std::size_t> best;
    double best_d = std::numeric_limits<double>::infinity();
    for (int j = cj - 2; j <= cj + 2; ++j)
      for (int i = ci - 2; i <= ci + 2; ++i) {
        if (i < 0 || j < 0 || i >= nx_ || j >= ny_ || !free_[index(i, j)]) continue;
        const double dist = (centre(i, j) - p).norm();
        if (dist < best_d) best_d = dist, best = index(i, j);
      }
    return best;
  }

  const Draft& d_;
  double cell_ = 0.1;
  int nx_ = 0, ny_ = 0;
  std::vector<bool> free_;
};

bool all_reachable(const Draft& d) {
  const FreeGrid grid(d, d.radius + 0.05);
  for (const RobotDraft& r : d.robots)
    if (r.goal && !grid.connected(r.start, *r.goal)) return false;
  return true;
}

// Starts and goals clear of the obstacles and walls, and of each other.
bool placements_clear(const Draft& d) {
  const double r = d.radius;
  for (std::size_t i = 0; i < d.robots.size(); ++i) {
    const RobotDraft& a = d.robots[i];
    if (clearance(d, a.start) < r + 0.2) return false;
    if (a.goal && clearance(d, *a.goal) < r + 0.2) return false;
    for (std::size_t j = i + 1; j < d.robots.size(); ++j) {
      const RobotDraft& b = d.robots[j];
      if ((a.start - b.start).norm() < 2.0 * r + 0.3) return false;
      if (a.goal && b.goal && (*a.goal - *b.goal).norm() < 4.0 * r) return false;
    }
  }
  return true;
}

// Heading from p toward q, with a little of a user's sloppiness.
double facing(Rng& rng, const Vector2d& p, const Vector2d& q, double sloppy = 0.3) {
  const Vector2d d = q - p;
  return std::atan2(d.y(), d.x()) + rng.uniform(-sloppy, sloppy);
}

Box square(double half) {
  return {Vector2d(-half, -half), Vector2d(half, half)};
}

// Obstacles placed at random in `region` (a centre and a half-size), `count` of them, clear of
// the robots' starts and goals, of sizes in [lo, hi]; as many as fit in a few hundred tries.
void scatter_obstacles(Rng& rng, Draft& d, int count, const Vector2d& centre, const Vector2d& half,
                       double lo, double hi, double keep_clear) {
  std::vector<Vector2d> keep;
  for (const RobotDraft& r : d.robots) {
    keep.push_back(r.start);
    if (r.goal) keep.push_back(*r.goal);
  }
  for (int tries = 0; tries < 400 && static_cast<int>(d.obstacles.size()) < count; ++tries) {
    const Vector2d c =
        centre + Vector2d(rng.uniform(-half.x(), half.x()), rng.uniform(-half.y(), half.y()));
    environment::Obstacle o =
        random_shape(rng, numbered('O', d.obstacles.size() + 1), c, rng.uniform(lo, hi));
    if (fits(d, o, keep, keep_clear)) d.obstacles.push_back(std::move(o));
  }
}

// ---- families ------------------------------------------------------------------------------

// 2-6 robots from a circle to points across it (not exactly antipodal), 0-8 obstacles inside.
bool draw_cross(Rng& rng, Draft& d) {
  const int n = 2 + static_cast<int>(rng.below(5));
  const double R = round_to(rng.uniform(4.0, 8.0), 0.1);
  d.bounds = square(R + 2.0);
  for (int k = 0; k < n; ++k) {
    const double a = rng.uniform(0.0, 2.0 * kPi);
    const double b = a + kPi + rng.uniform(-0.7, 0.7);
    RobotDraft r;
    r.id = numbered('R', static_cast<std::size_t>(k) + 1);
    r.start = R * Vector2d(std::cos(a), std::sin(a));
    r.goal = R * rng.uniform(0.8, 1.0) * Vector2d(std::cos(b), std::sin(b));
    r.heading = facing(rng, r.start, *r.goal);
    d.robots.push_back(r);
  }
  if (!placements_clear(d)) return false;
  const int obstacles = static_cast<int>(rng.below(9));
  scatter_obstacles(rng, d, obstacles, Vector2d::Zero(), Vector2d(0.7 * R, 0.7 * R), 0.3, 1.2,
                    d.radius + 0.6);
  d.summary = std::to_string(n) + " robots crossing a circle of radius " + num(R) + " m, " +
              std::to_string(d.obstacles.size()) + " obstacles";
  return true;
}

// N = 4-32 robots on a circle, each to the opposite point; half of them round central obstacles.
bool draw_swap(Rng& rng, Draft& d) {
  const int n = 4 + static_cast<int>(rng.below(29));
  const double spacing = 4.0 * d.radius + 0.5;  // between neighbours on the circle
  const double fit = std::max(3.0, n * spacing / (2.0 * kPi));
  const double R = round_to(rng.uniform(fit, fit + 3.0), 0.1);
  d.bounds = square(R + 2.0);
  const double phase = rng.uniform(0.0, 2.0 * kPi / n);
  for (int k = 0; k < n; ++k) {
    const double a = phase + 2.0 * kPi * k / n;
    RobotDraft r;
    r.id = numbered('R', static_cast<std::size_t>(k) + 1);
    r.start = R * Vector2d(std::cos(a), std::sin(a));
    r.goal = -r.start;
    r.heading = facing(rng, r.start, *r.goal, 0.1);
    d.robots.push_back(r);
  }
  const bool central = rng.bernoulli(0.5);
  if (central) {
    const int count = 1 + static_cast<int>(rng.below(3));
    scatter_obstacles(rng, d, count, Vector2d::Zero(), Vector2d(0.25 * R, 0.25 * R), 0.4,
                      std::max(0.5, 0.2 * R), d.radius + 1.0);
  }
  d.summary = std::to_string(n) + " robots swapping across a circle of radius " + num(R) + " m" +
              (central ? ", " + std::to_string(d.obstacles.size()) + " central obstacles" : "");
  return true;
}

// Head-on rows (k = 1-4 lanes, a robot at each end of each lane), or two parallel lanes in
// opposite directions with an obstacle between them.
bool draw_pass(Rng& rng, Draft& d) {
  const double L = round_to(rng.uniform(6.0, 14.0), 0.1);
  if (rng.bernoulli(0.5)) {
    const int lanes = 1 + static_cast<int>(rng.below(4));
    const double gap = round_to(rng.uniform(4.0, 8.0) * d.radius, 0.01);
    const double width = (lanes - 1) * gap;
    d.bounds = {Vector2d(-L / 2 - 2.0, -width / 2 - 2.5), Vector2d(L / 2 + 2.0, width / 2 + 2.5)};
    for (int k = 0; k < lanes; ++k) {
      const double y = -width / 2 + k * gap + rng.uniform(-0.1, 0.1) * d.radius;
      for (int side = 0; side < 2; ++side) {
        RobotDraft r;
        r.id = numbered('R', d.robots.size() + 1);
        const double x = side == 0 ? -L / 2 : L / 2;
        r.start = {x, y};
        r.goal = Vector2d(-x, y);
        r.heading = facing(rng, r.start, *r.goal, 0.1);
        d.robots.push_back(r);
      }
    }
    d.summary =
        std::to_string(lanes) + " lanes " + num(gap) + " m apart, head-on over " + num(L) + " m";
    return placements_clear(d);
  }
  const double between = round_to(rng.uniform(1.2, 3.0), 0.1);  // lane to lane
  const double room = between / 2 - d.radius - 0.25;  // what the obstacle may take of each side
  if (room < 0.15) return false;
  d.bounds = {Vector2d(-L / 2 - 2.0, -between / 2 - 2.5), Vector2d(L / 2 + 2.0, between / 2 + 2.5)};
  for (int side = 0; side < 2; ++side) {
    RobotDraft r;
    r.id = numbered('R', static_cast<std::size_t>(side) + 1);
    const double y = side == 0 ? -between / 2 : between / 2;
    const double x = side == 0 ? -L / 2 : L / 2;
    r.start = {x, y};
    r.goal = Vector2d(-x, y);
    r.heading = facing(rng, r.start, *r.goal, 0.1);
    d.robots.push_back(r);
  }
  const Vector2d c(rng.uniform(-0.2, 0.2) * L, 0.0);
  environment::Obstacle o = random_shape(rng, "O1", c, round_to(rng.uniform(0.15, room), 0.01));
  // The shape keeps clear of both lanes (a polygon's vertices may stray toward one): else the
  // circle that fits.
  const auto clear_of_lanes = [&](const environment::Obstacle& shape) {
    for (double x = -L / 2; x <= L / 2; x += 0.05)
      for (double y : {-between / 2, between / 2})
        if (environment::signed_distance(Vector2d(x, y), shape) < d.radius + 0.2) return false;
    return true;
  };
  if (!clear_of_lanes(o)) o = {"O1", environment::Circle{c, round_to(room, 0.01)}};
  d.obstacles.push_back(std::move(o));
  d.summary = "2 parallel lanes " + num(between) + " m apart in opposite directions over " +
              num(L) + " m, an obstacle between them";
  return placements_clear(d);
}

// A wall across the arena with one gap of 4-6 radii; robots on both sides go to the other side.
bool draw_corridor(Rng& rng, Draft& d) {
  const double W = round_to(rng.uniform(5.0, 8.0), 0.1), H = round_to(rng.uniform(6.0, 12.0), 0.1);
  d.bounds = {Vector2d(-W, -H / 2), Vector2d(W, H / 2)};
  const double t = round_to(rng.uniform(0.3, 1.0), 0.01);
  const double gap = round_to(rng.uniform(4.0, 6.0) * d.radius, 0.01);
  const double yc = round_to(rng.uniform(-H / 2 + gap / 2 + 1.0, H / 2 - gap / 2 - 1.0), 0.01);
  const double lo = d.bounds.min.y(), hi = d.bounds.max.y();
  d.obstacles.push_back(
      {"W1", environment::Polygon{
                 {{-t / 2, lo}, {t / 2, lo}, {t / 2, yc - gap / 2}, {-t / 2, yc - gap / 2}}}});
  d.obstacles.push_back(
      {"W2", environment::Polygon{
                 {{-t / 2, yc + gap / 2}, {t / 2, yc + gap / 2}, {t / 2, hi}, {-t / 2, hi}}}});
  const int left = 1 + static_cast<int>(rng.below(4)), right = 1 + static_cast<int>(rng.below(4));
  for (int side = 0; side < 2; ++side) {
    const int count = side == 0 ? left : right;
    const double s = side == 0 ? -1.0 : 1.0;
    for (int k = 0; k < count; ++k) {
      bool placed = false;
      for (int tries = 0; tries < 200 && !placed; ++tries) {
        RobotDraft r;
        r.id = numbered('R', d.robots.size() + 1);
        r.start = {s * rng.uniform(1.5, W - 1.0), rng.uniform(lo + 1.0, hi - 1.0)};
        r.goal = Vector2d(-s * rng.uniform(1.5, W - 1.0), rng.uniform(lo + 1.0, hi - 1.0));
        r.heading = facing(rng, r.start, Vector2d(0.0, yc), 0.4);
        d.robots.push_back(r);
        placed = placements_clear(d);
        if (!placed) d.robots.pop_back();
      }
      if (!placed) return false;
    }
  }
  d.summary = std::to_string(left) + " + " + std::to_string(right) +
              " robots crossing a wall through one gap " + num(gap) + " m wide";
  return true;
}

// 8-20 robots at random among obstacles covering 5-15 % of the area, to random goals.
bool draw_clutter(Rng& rng, Draft& d) {
  const int n = 8 + static_cast<int>(rng.below(13));
  const double per_robot = rng.uniform(8.0, 14.0);  // m^2 of free floor per robot
  const double cover = rng.uniform(0.05, 0.15);
  const double side = round_to(std::sqrt(n * per_robot / (1.0 - cover)), 0.1);
  d.bounds = square(side / 2);
  double covered = 0.0;
  for (int tries = 0; tries < 2000 && covered < cover * side * side; ++tries) {
    const Vector2d c(rng.uniform(-side / 2, side / 2), rng.uniform(-side / 2, side / 2));
    environment::Obstacle o =
        random_shape(rng, numbered('O', d.obstacles.size() + 1), c, rng.uniform(0.3, 1.0));
    if (!fits(d, o, {}, 0.0)) continue;
    covered += obstacle_area(o);
    d.obstacles.push_back(std::move(o));
  }
  const auto free_point = [&](const std::vector<Vector2d>& others,
                              double apart) -> std::optional<Vector2d> {
    for (int tries = 0; tries < 2000; ++tries) {
      const Vector2d p(rng.uniform(-side / 2, side / 2), rng.uniform(-side / 2, side / 2));
      if (clearance(d, p) < 2.0 * d.radius + 0.2) continue;
      if (std::any_of(others.begin(), others.end(),
                      [&](const Vector2d& q) { return (q - p).norm() < apart; }))
        continue;
      return p;
    }
    return std::nullopt;
  };
  std::vector<Vector2d> starts, goals;
  for (int k = 0; k < n; ++k) {
    const auto s = free_point(starts, 4.0 * d.radius);
    if (!s) return false;
    starts.push_back(*s);
    std::optional<Vector2d> g;
    for (int tries = 0; tries < 50; ++tries) {
      g = free_point(goals, 4.0 * d.radius);
      if (g && (*g - *s).norm() >= side / 3) break;
      g.reset();
    }
    if (!g) return false;
    goals.push_back(*g);
    RobotDraft r;
    r.id = numbered('R', static_cast<std::size_t>(k) + 1);
    r.start = *s;
    r.goal = *g;
    r.heading = rng.uniform(-kPi, kPi);
    d.robots.push_back(r);
  }
  char share[16];
  std::snprintf(share, sizeof share, "%.0f", 100.0 * covered / (side * side));
  d.summary = std::to_string(n) + " robots at random in " + num(side) + " x " + num(side) + " m, " +
              std::to_string(d.obstacles.size()) + " obstacles over " + share + " % of it";
  return placements_clear(d);
}

// A leader and 2-4 followers in a wedge, a column or a row, across an area with 2-6 obstacles.
bool draw_formation(Rng& rng, Draft& d) {
  const int followers = 2 + static_cast<int>(rng.below(3));
  const double spacing = round_to(rng.uniform(3.0, 6.0) * d.radius, 0.01);
  const int shape = static_cast<int>(rng.below(3));  // wedge, column, row
  std::vector<Vector2d> offsets;
  for (int k = 0; k < followers; ++k) {
    const double rank = 1 + k / 2, side = k % 2 == 0 ? 1.0 : -1.0;
    if (shape == 0) offsets.emplace_back(-rank * spacing, side * rank * spacing);
    if (shape == 1) offsets.emplace_back(-(k + 1) * spacing, 0.0);
    if (shape == 2) offsets.emplace_back(0.0, side * rank * spacing);
  }
  const double L = round_to(rng.uniform(10.0, 20.0), 0.1);
  const double width = 2.0 * (1 + followers / 2) * spacing + 6.0;
  d.bounds = {Vector2d(-4.0 - followers * spacing, -width / 2), Vector2d(L + 3.0, width / 2)};
  const double heading = rng.uniform(-0.2, 0.2);
  RobotDraft leader;
  leader.id = "R1";
  leader.start = Vector2d::Zero();
  leader.goal = Vector2d(L, rng.uniform(-0.3, 0.3) * width / 2);
  leader.heading = heading;
  d.robots.push_back(leader);
  for (int k = 0; k < followers; ++k) {
    RobotDraft f;
    f.id = numbered('R', static_cast<std::size_t>(k) + 2);
    const Vector2d& o = offsets[static_cast<std::size_t>(k)];
    f.start = Vector2d(std::cos(heading) * o.x() - std::sin(heading) * o.y(),
                       std::sin(heading) * o.x() + std::cos(heading) * o.y());
    f.heading = heading;
    f.leader = "R1";
    f.offset = o;
    d.robots.push_back(f);
  }
  if (!placements_clear(d)) return false;
  const int count = 2 + static_cast<int>(rng.below(5));
  scatter_obstacles(rng, d, count, Vector2d(L / 2, 0.0), Vector2d(0.35 * L, width / 2 - 1.0), 0.3,
                    1.0, (1 + followers / 2) * spacing + d.radius + 0.5);
  static constexpr std::array<const char*, 3> kShapes = {"wedge", "column", "row"};
  d.summary = "a leader and " + std::to_string(followers) + " followers in a " +
              kShapes[static_cast<std::size_t>(shape)] + " " + num(spacing) + " m apart, " +
              std::to_string(d.obstacles.size()) + " obstacles over " + num(L) + " m";
  return true;
}

// One robot that finds its pose from one landmark 2-15 m away (height 0-3 m), the sensors'
// noise 0-3 times the docs' levels, obstacles on its way.
bool draw_landmark(Rng& rng, Draft& d) {
  LandmarkDraft l;
  const double a = rng.uniform(-kPi, kPi), dist = rng.uniform(2.0, 15.0);
  l.position = dist * Vector2d(std::cos(a), std::sin(a));
  l.height = round_to(rng.uniform(0.0, 3.0), 0.1);
  l.noise_scale = round_to(rng.uniform(0.0, 3.0), 0.1);
  const double b = rng.uniform(-kPi, kPi), to = rng.uniform(5.0, 12.0);
  RobotDraft r;
  r.id = "R1";
  r.start = Vector2d::Zero();
  r.goal = to * Vector2d(std::cos(b), std::sin(b));
  r.heading = rng.uniform(-kPi, kPi);
  d.robots.push_back(r);
  const Vector2d lo = l.position.cwiseMin(r.goal->cwiseMin(Vector2d::Zero())) - Vector2d(3, 3);
  const Vector2d hi = l.position.cwiseMax(r.goal->cwiseMax(Vector2d::Zero())) + Vector2d(3, 3);
  d.bounds = {Vector2d(round_to(lo.x(), 0.1), round_to(lo.y(), 0.1)),
              Vector2d(round_to(hi.x(), 0.1), round_to(hi.y(), 0.1))};
  d.landmark = l;
  const int count = 1 + static_cast<int>(rng.below(4));
  // Obstacles about the way, clear of the start (the robot seeks there) and of the goal.
  scatter_obstacles(rng, d, count, 0.5 * *r.goal, Vector2d(0.4 * to, 0.4 * to), 0.3, 0.9, 2.0);
  d.summary = "a landmark " + num(dist) + " m away at " + num(l.height) + " m height, noise " +
              num(l.noise_scale) + " x the docs' levels, " + std::to_string(d.obstacles.size()) +
              " obstacles, the goal " + num(to) + " m away";
  return placements_clear(d);
}

// ---- the file ------------------------------------------------------------------------------

double lower_bound(const Draft& d) {
  double lb = 0.0;
  for (const RobotDraft& r : d.robots)
    if (r.goal) lb = std::max(lb, (*r.goal - r.start).norm() / d.v_max);
  return lb;
}

std::string render(const std::string& family, std::uint64_t seed, const Draft& d, double lb) {
  std::ostringstream y;
  const std::string name = family + "-" + std::to_string(seed);
  y << "# robocoop generate " << family << " --seed " << seed << " (robocoop " << ROBOCOOP_VERSION
    << "): " << d.summary << ".\n"
    << "# Only what a user writes first; every other setting is its default (robocoop check "
       "--explain).\n"
    << "# Straight-line lower bound on the makespan: " << num(lb)
    << " s (max over the robots of distance / v_max); duration 3 x that + 60 s.\n"
    << "robocoop: 1\n"
    << "name: " << name << "\n"
    << "seed: " << seed << "\n"
    << "duration: " << num(std::ceil(3.0 * lb + 60.0)) << "\n"
    << "world:\n"
    << "  bounds: { min: " << point(d.bounds.min) << ", max: " << point(d.bounds.max) << " }\n";
  if (!d.obstacles.empty()) {
    y << "  obstacles:\n";
    for (const environment::Obstacle& o : d.obstacles) {
      y << "    - { id: " << o.id << ", ";
      if (const auto* c = std::get_if<environment::Circle>(&o.shape)) {
        y << "circle: { center: " << point(c->center) << ", radius: " << num(c->radius) << " } }\n";
      } else {
        y << "polygon: [";
        const auto& v = std::get<environment::Polygon>(o.shape).vertices;
        for (std::size_t k = 0; k < v.size(); ++k) y << (k ? ", " : "") << point(v[k]);
        y << "] }\n";
      }
    }
  }
  if (d.landmark)
    y << "  landmarks:\n    - { id: L1, position: [" << num(d.landmark->position.x()) << ", "
      << num(d.landmark->position.y()) << ", " << num(d.landmark->height) << "] }\n";
  y << "families:\n  Robot:\n"
    << "    radius: " << num(d.radius) << "\n"
    << "    limits: { v_max: " << num(d.v_max) << ", w_max: " << num(d.w_max) << " }\n";
  if (d.landmark) {
    const double s = d.landmark->noise_scale;
    y << "    sensors: { bearing: { noise_std: " << num(s * kDocsAngleNoise)
      << " }, compass: { noise_std: " << num(s * kDocsAngleNoise)
      << " }, odometry: { noise_std: " << num(s * kDocsOdometryNoise) << " } }\n"
      << "    localisation: { method: mono-landmark }\n";
  }
  y << "agents:\n";
  for (const RobotDraft& r : d.robots) {
    y << "  - { id: " << r.id << ", family: Robot, pose: [" << num(r.start.x()) << ", "
      << num(r.start.y()) << ", " << num(behaviours::wrap_angle(r.heading)) << "]";
    if (r.goal) y << ", goal: " << point(*r.goal);
    if (!r.leader.empty()) y << ", leader: " << r.leader << ", offset: " << point(r.offset);
    y << " }\n";
  }
  return y.str();
}

}  // namespace

std::span<const std::string_view> generated_families() {
  return kFamilies;
}

bool is_generated_family(std::string_view family) {
  return std::find(kFamilies.begin(), kFamilies.end(), family) != kFamilies.end();
}

GeneratedScenario generate_scenario(std::string_view family, std::uint64_t seed) {
  using Draw = bool (*)(Rng&, Draft&);
  static constexpr std::array<Draw, 7> kDraw = {
      draw_cross, draw_swap, draw_pass, draw_corridor, draw_clutter, draw_formation, draw_landmark};
  const auto it = std::find(kFamilies.begin(), kFamilies.end(), family);
  if (it == kFamilies.end())
    throw std::invalid_argument("unknown scenario family '" + std::string(family) + "'");
  const Draw draw = kDraw[static_cast<std::size_t>(it - kFamilies.begin())];
  // Draws that do not fit (crowded starts, an unreachable goal) are drawn again from the same
  // stream: the scenario stays a function of (family, seed).
  Rng rng = Rng::stream(seed, environment::hash_name(family), environment::Purpose::layout);
  for (int attempt = 0; attempt < 1000; ++attempt) {
    Draft d;
    draw_robot(rng, d);
    if (!draw(rng, d) || !placements_clear(d) || !all_reachable(d)) continue;
    GeneratedScenario g;
    g.family = std::string(family);
    g.seed = seed;
    g.name = g.family + "-" + std::to_string(seed);
    g.lower_bound_s = lower_bound(d);
    g.yaml = render(g.family, seed, d, g.lower_bound_s);
    return g;
  }
  throw std::runtime_error("could not draw a " + std::string(family) + " scenario from seed " +
                           std::to_string(seed));
}

std::string generated_reference(std::string_view family, std::uint64_t seed) {
  return "generate:" + std::string(family) + ":" + std::to_string(seed);
}

std::optional<GeneratedReference> parse_generated_reference(std::string_view text) {
  constexpr std::string_view prefix = "generate:";
  if (text.substr(0, prefix.size()) != prefix) return std::nullopt;
  text.remove_prefix(prefix.size());
  const auto colon = text.find(':');
  if (colon == std::string_view::npos) return std::nullopt;
  GeneratedReference r{std::string(text.substr(0, colon)), 0};
  if (!is_generated_family(r.family)) return std::nullopt;
  const std::string_view digits = text.substr(colon + 1);
  if (digits.empty() || digits.size() > 19 ||
      digits.find_first_not_of("0123456789") != std::string_view::npos)
    return std::nullopt;
  for (char c : digits) r.seed = r.seed * 10 + static_cast<std::uint64_t>(c - '0');
  return r;
}

}  // namespace robocoop::experiments
