#include "robocoop/behaviours/perception/scan_obstacles.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

namespace robocoop::behaviours {

using Eigen::Vector2d;

namespace {

constexpr double pi = std::numbers::pi;

double non_negative(double x) {
  return std::isfinite(x) && x > 0.0 ? x : 0.0;
}

// The parameters with anything negative or non-finite made harmless (0, or 1 point), so that no
// setting can make an output non-finite.
ScanPerceptionParams sanitised(const ScanPerceptionParams& p) {
  ScanPerceptionParams s = p;
  s.noise_std = non_negative(p.noise_std);
  s.cluster_gap = non_negative(p.cluster_gap);
  s.cluster_gap_beams = non_negative(p.cluster_gap_beams);
  s.min_points = std::max(p.min_points, 1);
  s.point_radius = non_negative(p.point_radius);
  s.line_tolerance = non_negative(p.line_tolerance);
  s.circle_tolerance = non_negative(p.circle_tolerance);
  s.max_circle_radius = non_negative(p.max_circle_radius);
  s.max_radius_std = non_negative(p.max_radius_std);
  s.max_relative_radius_std = non_negative(p.max_relative_radius_std);
  return s;
}

bool is_return(double r, double range_max) {
  return std::isfinite(r) && r > 0.0 && r < range_max;
}

// The angle between neighbouring beams; beyond half a turn a neighbour is no nearer.
double spacing_of(double angle_increment) {
  return std::min(std::abs(angle_increment), pi);
}

// Two consecutive returns, at ranges r_a and r_b, are one surface when no farther apart than
// this: the gap grows with the beam spacing at the nearer range (Borges & Aldon 2004), and the
// range noise of the two can add up to about 3 sigma.
double join_distance(double r_a, double r_b, double spacing, const ScanPerceptionParams& p) {
  const double by_beams = p.cluster_gap_beams * std::min(r_a, r_b) * spacing;
  return std::max(p.cluster_gap, by_beams) + 3.0 * p.noise_std;
}

Vector2d centroid(std::span<const Vector2d> pts) {
  Vector2d m = Vector2d::Zero();
  for (const Vector2d& p : pts) m += p;
  return m / static_cast<double>(pts.size());
}

// --- Circle fit ------------------------------------------------------------------------------

// Pratt's fit by Newton's method on its characteristic polynomial, on centred data, as in
// Chernov's published CircleFitByPratt (Chernov 2010, ch. 5). Newton's method from 0 converges
// to the smallest non-negative root, Pratt's fit; at x = 0 the formulas give Kasa's fit, the
// fallback when Newton's method goes astray.
std::optional<Circle> pratt_fit(std::span<const Vector2d> pts) {
  const Vector2d m = centroid(pts);
  double mxx = 0.0, myy = 0.0, mxy = 0.0, mxz = 0.0, myz = 0.0, mzz = 0.0;
  for (const Vector2d& p : pts) {
    const double x = p.x() - m.x(), y = p.y() - m.y(), z = x * x + y * y;
    mxx += x * x;
    myy += y * y;
    mxy += x * y;
    mxz += x * z;
    myz += y * z;
    mzz += z * z;
  }
  const double n = static_cast<double>(pts.size());
  mxx /= n;
  myy /= n;
  mxy /= n;
  mxz /= n;
  myz /= n;
  mzz /= n;
  const double mz = mxx + myy;
  if (!(mz > 0.0) || !std::isfinite(mzz)) return std::nullopt;  // coincident or overflowing
  const double cov_xy = mxx * myy - mxy * mxy;
  const double a2 = 4.0 * cov_xy - 3.0 * mz * mz - mzz;
  const double a1 = mzz * mz + 4.0 * cov_xy * mz - mxz * mxz - myz * myz - mz * mz * mz;
  const double a0 =
      mxz * mxz * myy + myz * myz * mxx - mzz * cov_xy - 2.0 * mxz * myz * mxy + mz * mz * cov_xy;
  double x = 0.0, y = std::numeric_limits<double>::infinity();
  for (int iter = 0; iter < 20; ++iter) {
    const double y_old = y;
    y = a0 + x * (a1 + x * (a2 + 4.0 * x * x));
    if (std::abs(y) > std::abs(y_old)) {  // going the wrong way: settle for Kasa's
      x = 0.0;
      break;
    }
    const double dy = a1 + x * (2.0 * a2 + 16.0 * x * x);
    const double x_old = x;
    x = x_old - y / dy;
    if (!std::isfinite(x) || x < 0.0) {
      x = 0.0;
      break;
    }
    if (std::abs(x - x_old) <= 1e-12 * std::abs(x)) break;
  }
  const double det = x * x - x * mz + cov_xy;
  // Collinear points: no circle (det is 0 but for rounding).
  if (!(std::abs(det) > 1e-12 * mz * mz)) return std::nullopt;
  const Vector2d c((mxz * (myy - x) - myz * mxy) / (2.0 * det),
                   (myz * (mxx - x) - mxz * mxy) / (2.0 * det));
  Circle out{m + c, std::sqrt(c.squaredNorm() + mz + 2.0 * x)};
  if (!out.center.allFinite() || !std::isfinite(out.radius)) return std::nullopt;
  return out;
}

// The geometric least-squares problem's cost (sum of squared distances |p - c| - r), its
// Gauss-Newton normal matrix J^T J and gradient J^T e, in (c_x, c_y, r).
struct GeometricResiduals {
  double cost = 0.0;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
};

GeometricResiduals geometric_residuals(std::span<const Vector2d> pts, const Circle& c) {
  GeometricResiduals g;
  for (const Vector2d& p : pts) {
    const Vector2d d = p - c.center;
    const double r = d.norm();
    const double e = r - c.radius;
    // At the centre the direction is undefined: only the radius moves that residual.
    const Eigen::Vector3d j =
        r > 0.0 ? Eigen::Vector3d(-d.x() / r, -d.y() / r, -1.0) : Eigen::Vector3d(0.0, 0.0, -1.0);
    g.cost += e * e;
    g.normal += j * j.transpose();
    g.gradient += j * e;
  }
  return g;
}

// Levenberg-Marquardt on the geometric distances from the algebraic fit (Chernov & Lesort
// 2005): the algebraic fit is biased on the short arcs a range sensor sees; the geometric one
// is the maximum-likelihood fit for Gaussian noise across the circle.
Circle geometric_refinement(std::span<const Vector2d> pts, Circle c) {
  double lambda = 1e-3;
  GeometricResiduals now = geometric_residuals(pts, c);
  for (int iter = 0; iter < 30 && lambda < 1e10; ++iter) {
    Eigen::Matrix3d a = now.normal;
    a.diagonal() *= 1.0 + lambda;  // Marquardt's scaling: each parameter damped on its own scale
    const Eigen::Vector3d step = a.ldlt().solve(-now.gradient);
    if (!step.allFinite()) break;
    const Circle trial{c.center + step.head<2>(), c.radius + step.z()};
    const GeometricResiduals next = geometric_residuals(pts, trial);
    if (next.cost < now.cost) {
      c = trial;
      now = next;
      lambda *= 0.1;
      if (step.norm() <= 1e-10 * (1.0 + std::abs(c.radius))) break;
    } else {
      lambda *= 10.0;
    }
  }
  return c;
}

// 1-sigma of the fitted radius: sigma^2 (J^T J)^-1 at the solution, the usual linearised
// covariance of a least-squares estimate. Nothing when J^T J is singular.
std::optional<double> radius_std(const Eigen::Matrix3d& normal, double sigma) {
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(normal);
  const double largest = normal.diagonal().maxCoeff();
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      !(ldlt.vectorD().minCoeff() > 1e-14 * largest))
    return std::nullopt;
  const Eigen::Vector3d e_r = ldlt.solve(Eigen::Vector3d::UnitZ());
  const double var = sigma * sigma * e_r.z();
  return std::isfinite(var) && var >= 0.0 ? std::optional<double>(std::sqrt(var)) : std::nullopt;
}

// --- Split and merge -------------------------------------------------------------------------

// A total-least-squares line: through the centroid along the principal direction.
struct Line {
  Vector2d point;
  Vector2d direction;  // unit
};

Line fit_line(std::span<const Vector2d> pts) {
  const Vector2d m = centroid(pts);
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (const Vector2d& p : pts) {
    const Vector2d d = p - m;
    sxx += d.x() * d.x();
    syy += d.y() * d.y();
    sxy += d.x() * d.y();
  }
  const double angle = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  return {m, Vector2d(std::cos(angle), std::sin(angle))};
}

double distance_to_line(const Vector2d& p, const Line& l) {
  const Vector2d d = p - l.point;
  return std::abs(d.x() * l.direction.y() - d.y() * l.direction.x());
}

Vector2d project(const Vector2d& p, const Line& l) {
  return l.point + (p - l.point).dot(l.direction) * l.direction;
}

double worst_fit(std::span<const Vector2d> pts) {
  const Line l = fit_line(pts);
  double worst = 0.0;
  for (const Vector2d& p : pts) worst = std::max(worst, distance_to_line(p, l));
  return worst;
}

// Iterative end-point fit: the indices where the chain is split, first and last included. The
// distance is to the chord as a segment, so that a loop's chord (both ends the same point)
// still splits at its farthest point. An explicit stack: a long scan must not recurse deeply.
std::vector<std::size_t> split_points(std::span<const Vector2d> pts, double tolerance) {
  std::vector<std::size_t> breaks{0, pts.size() - 1};
  std::vector<std::pair<std::size_t, std::size_t>> spans{{0, pts.size() - 1}};
  while (!spans.empty()) {
    const auto [i, j] = spans.back();
    spans.pop_back();
    double worst = tolerance;
    std::size_t at = i;
    for (std::size_t k = i + 1; k < j; ++k) {
      const double d = distance_to_segment(pts[k], pts[i], pts[j]);
      if (d > worst) {
        worst = d;
        at = k;
      }
    }
    if (at == i) continue;
    breaks.push_back(at);
    spans.emplace_back(i, at);
    spans.emplace_back(at, j);
  }
  std::sort(breaks.begin(), breaks.end());
  return breaks;
}

// Removes the breaks between neighbours whose joint line still fits, until none does.
void merge_pieces(std::span<const Vector2d> pts, std::vector<std::size_t>& breaks,
                  double tolerance) {
  for (bool merged = true; merged;) {
    merged = false;
    for (std::size_t b = 1; b + 1 < breaks.size(); ++b) {
      const std::size_t first = breaks[b - 1], last = breaks[b + 1];
      if (worst_fit(pts.subspan(first, last - first + 1)) <= tolerance) {
        breaks.erase(breaks.begin() + static_cast<std::ptrdiff_t>(b));
        merged = true;
        break;
      }
    }
  }
}

// Where two neighbouring pieces' lines meet, if they meet near their common point `shared`
// (within `reach`); nearly parallel lines meet nowhere useful.
std::optional<Vector2d> corner(const Line& a, const Line& b, const Vector2d& shared, double reach) {
  const double cross = a.direction.x() * b.direction.y() - a.direction.y() * b.direction.x();
  if (std::abs(cross) < 0.1) return std::nullopt;  // under ~6 degrees apart
  const Vector2d d = b.point - a.point;
  const double t = (d.x() * b.direction.y() - d.y() * b.direction.x()) / cross;
  const Vector2d q = a.point + t * a.direction;
  if (!q.allFinite() || (q - shared).norm() > reach) return std::nullopt;
  return q;
}

// --- Model choice ----------------------------------------------------------------------------

// A small circle enclosing the points, placed behind them as seen from the sensor (at the
// origin): its near side is at the nearest return, so the clearance along the beam is right.
Circle enclosing_circle(std::span<const Vector2d> pts, double beam_spacing,
                        const ScanPerceptionParams& p) {
  const Vector2d m = centroid(pts);
  double nearest = std::numeric_limits<double>::infinity();
  for (const Vector2d& q : pts) nearest = std::min(nearest, q.norm());
  const double r = std::min(std::max(p.point_radius, 0.5 * nearest * beam_spacing),
                            std::max(p.max_circle_radius, p.point_radius));
  const double range = m.norm();
  const Vector2d behind = range > 0.0 ? Vector2d(m / range) : Vector2d(1.0, 0.0);
  Circle c{m + r * behind, r};
  for (const Vector2d& q : pts) c.radius = std::max(c.radius, (q - c.center).norm());
  return c;
}

// The circle hypothesis holds: a good, small, well-determined fit that the robot sees from
// outside, bulging toward it (its centre beyond the points).
bool plausible_circle(const CircleFit& f, std::span<const Vector2d> pts,
                      const ScanPerceptionParams& p) {
  const Vector2d m = centroid(pts);
  return f.rms <= p.circle_tolerance + 1.5 * p.noise_std &&
         f.circle.radius <= p.max_circle_radius && f.radius_std <= p.max_radius_std &&
         f.radius_std <= p.max_relative_radius_std * f.circle.radius &&
         f.circle.center.norm() > f.circle.radius && (f.circle.center - m).dot(m) > 0.0;
}

Vector2d to_world(const Vector2d& p, const Pose2& pose) {
  const double c = std::cos(pose.theta), s = std::sin(pose.theta);
  return {pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y()};
}

Obstacle to_world(const Obstacle& o, const Pose2& pose) {
  if (const Circle* c = std::get_if<Circle>(&o))
    return Circle{to_world(c->center, pose), c->radius};
  Polygon poly = std::get<Polygon>(o);
  for (Vector2d& v : poly.vertices) v = to_world(v, pose);
  return poly;
}

bool finite(const Obstacle& o) {
  if (const Circle* c = std::get_if<Circle>(&o))
    return c->center.allFinite() && std::isfinite(c->radius) && c->radius >= 0.0;
  const Polygon& poly = std::get<Polygon>(o);
  return !poly.vertices.empty() && std::all_of(poly.vertices.begin(), poly.vertices.end(),
                                               [](const Vector2d& v) { return v.allFinite(); });
}

}  // namespace

bool is_full_circle(std::size_t beams, double angle_increment) {
  if (beams == 0 || !std::isfinite(angle_increment) || angle_increment == 0.0) return false;
  const double span = static_cast<double>(beams) * std::abs(angle_increment);
  return std::abs(span - 2.0 * pi) <= 0.5 * std::abs(angle_increment);
}

std::vector<ScanCluster> cluster_scan(const ScanView& scan, const ScanPerceptionParams& params) {
  const ScanPerceptionParams p = sanitised(params);
  std::vector<ScanCluster> clusters;
  if (!std::isfinite(scan.angle_min) || !std::isfinite(scan.angle_increment)) return clusters;
  const double spacing = spacing_of(scan.angle_increment);
  const std::size_t n = scan.ranges.size();
  auto joined = [&](std::size_t a, std::size_t b, const Vector2d& pa, const Vector2d& pb) {
    return (pa - pb).norm() <= join_distance(scan.ranges[a], scan.ranges[b], spacing, p);
  };
  bool previous_returned = false;
  for (std::size_t k = 0; k < n; ++k) {
    const double r = scan.ranges[k];
    const double a = scan.angle_min + static_cast<double>(k) * scan.angle_increment;
    const Vector2d q(r * std::cos(a), r * std::sin(a));
    if (!is_return(r, scan.range_max) || !q.allFinite()) {
      previous_returned = false;  // the beam went through: what is on either side is apart
      continue;
    }
    if (!previous_returned || !joined(k - 1, k, clusters.back().points.back(), q))
      clusters.emplace_back();
    clusters.back().points.push_back(q);
    clusters.back().beams.push_back(k);
    previous_returned = true;
  }
  // Round a full circle the last beam neighbours the first: one surface across them is one
  // cluster (the last one's points first, keeping the beam order round the circle).
  if (scan.full_circle && n >= 2 && !clusters.empty() && clusters.front().beams.front() == 0 &&
      clusters.back().beams.back() == n - 1 &&
      joined(n - 1, 0, clusters.back().points.back(), clusters.front().points.front())) {
    if (clusters.size() == 1) {
      clusters.front().closed = clusters.front().points.size() >= 3;
    } else {
      ScanCluster& last = clusters.back();
      ScanCluster& first = clusters.front();
      last.points.insert(last.points.end(), first.points.begin(), first.points.end());
      last.beams.insert(last.beams.end(), first.beams.begin(), first.beams.end());
      first = std::move(last);
      clusters.pop_back();
    }
  }
  return clusters;
}

std::optional<CircleFit> fit_circle(std::span<const Vector2d> points, double noise_std) {
  if (points.size() < 3) return std::nullopt;
  const std::optional<Circle> algebraic = pratt_fit(points);
  if (!algebraic) return std::nullopt;
  const Circle c = geometric_refinement(points, *algebraic);
  if (!c.center.allFinite() || !std::isfinite(c.radius) || !(c.radius > 0.0)) return std::nullopt;
  const GeometricResiduals g = geometric_residuals(points, c);
  const double rms = std::sqrt(g.cost / static_cast<double>(points.size()));
  const std::optional<double> sd = radius_std(g.normal, std::max(non_negative(noise_std), rms));
  if (!std::isfinite(rms) || !sd) return std::nullopt;
  return CircleFit{c, rms, *sd};
}

std::vector<Polygon> split_and_merge(std::span<const Vector2d> chain, double tolerance,
                                     bool closed) {
  std::vector<Vector2d> pts(chain.begin(), chain.end());
  if (closed && pts.size() >= 3) pts.push_back(pts.front());
  if (pts.size() < 2) return {};
  tolerance = non_negative(tolerance);
  std::vector<std::size_t> breaks = split_points(pts, tolerance);
  merge_pieces(pts, breaks, tolerance);

  const std::span<const Vector2d> all(pts);
  std::vector<Line> lines;
  std::vector<Polygon> segments;
  for (std::size_t s = 0; s + 1 < breaks.size(); ++s) {
    const std::size_t i = breaks[s], j = breaks[s + 1];
    lines.push_back(fit_line(all.subspan(i, j - i + 1)));
    segments.push_back(Polygon{{project(pts[i], lines.back()), project(pts[j], lines.back())}});
  }
  // Neighbours share an end: where their lines meet near their common point, else that point.
  auto join = [&](std::size_t s, std::size_t t, std::size_t at) {
    const double before = at > 0 ? (pts[at] - pts[at - 1]).norm() : 0.0;
    const double after = at + 1 < pts.size() ? (pts[at + 1] - pts[at]).norm() : 0.0;
    const Vector2d end =
        corner(lines[s], lines[t], pts[at], tolerance + std::max(before, after)).value_or(pts[at]);
    segments[s].vertices[1] = end;
    segments[t].vertices[0] = end;
  };
  for (std::size_t s = 0; s + 1 < segments.size(); ++s) join(s, s + 1, breaks[s + 1]);
  if (closed && segments.size() >= 2) join(segments.size() - 1, 0, 0);
  return segments;
}

std::vector<Obstacle> cluster_obstacles(const ScanCluster& cluster, double beam_spacing,
                                        const ScanPerceptionParams& params) {
  const ScanPerceptionParams p = sanitised(params);
  const std::span<const Vector2d> pts(cluster.points);
  std::vector<Obstacle> out;
  if (pts.empty()) return out;
  beam_spacing = spacing_of(non_negative(beam_spacing));
  if (pts.size() < static_cast<std::size_t>(p.min_points)) {
    out.emplace_back(enclosing_circle(pts, beam_spacing, p));
    return out;
  }
  if (!cluster.closed) {
    const std::optional<CircleFit> fit = fit_circle(pts, p.noise_std);
    if (fit && plausible_circle(*fit, pts, p)) {
      out.emplace_back(fit->circle);
      return out;
    }
  }
  for (Polygon& s : split_and_merge(pts, p.line_tolerance + 2.0 * p.noise_std, cluster.closed))
    out.emplace_back(std::move(s));
  if (out.empty()) out.emplace_back(enclosing_circle(pts, beam_spacing, p));  // a lone point
  return out;
}

std::vector<Obstacle> obstacles_from_scan(const ScanView& scan, const Pose2& pose,
                                          const ScanPerceptionParams& params) {
  std::vector<Obstacle> out;
  const double spacing = spacing_of(scan.angle_increment);
  for (const ScanCluster& cluster : cluster_scan(scan, params)) {
    for (const Obstacle& o : cluster_obstacles(cluster, spacing, params)) {
      Obstacle w = to_world(o, pose);
      // Whatever the scan, nothing non-finite reaches the planner (a non-finite pose, ranges
      // large enough to overflow).
      if (finite(w)) out.push_back(std::move(w));
    }
  }
  return out;
}

}  // namespace robocoop::behaviours
