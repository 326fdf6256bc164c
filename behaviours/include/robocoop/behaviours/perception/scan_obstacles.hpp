#pragma once
// Perception (DESIGN.md §5): a range scan and the robot's pose estimate -> obstacle estimates in
// the world frame, circles and segments, for the planner when the map is unknown or partly known.
// Three steps, each its own function:
//   1. cluster_scan: consecutive returns closer than a range-proportional gap are one surface
//      (the adaptive breakpoint idea of Borges & Aldon, "Line extraction in 2D range images for
//      mobile robotics", J. Intell. Robot. Syst. 40, 2004); a miss between two returns separates
//      them; a full-circle scan is circular, so a surface across its first beam stays one.
//   2. fit_circle: Pratt's algebraic fit (V. Pratt, "Direct least-squares fitting of algebraic
//      surfaces", SIGGRAPH 1987, solved by Newton's method as in N. Chernov, "Circular and Linear
//      Regression", CRC 2010, ch. 5), refined by Levenberg-Marquardt on the geometric distances
//      (Chernov & Lesort, "Least squares fitting of circles", J. Math. Imaging Vis. 23, 2005).
//   3. split_and_merge: iterative end-point fit (Pavlidis & Horowitz, "Segmentation of plane
//      curves", IEEE Trans. Comput. C-23, 1974) then merging of neighbours whose joint
//      total-least-squares line still fits, as compared by Nguyen et al. ("A comparison of line
//      extraction algorithms using 2D range data", Auton. Robots 23, 2007).
// A cluster is a circle when the geometric fit is good, small enough, well determined and bulges
// toward the robot (an obstacle seen from outside is convex toward the viewer); otherwise it is a
// chain of segments, each a 2-vertex Polygon {a, b}, which signed_distance treats as the segment.
// A sensor sees only the near side of a circle: a fit on a short arc is ill-conditioned (its
// radius's standard deviation grows fast as the arc shrinks), and is then not believed. Every
// obstacle returned is finite, with a radius >= 0, whatever the scan.
#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "robocoop/behaviours/geometry/shapes.hpp"
#include "robocoop/behaviours/planning/obstacle.hpp"
#include "robocoop/behaviours/pose.hpp"

namespace robocoop::behaviours {

// A range scan laid out like sensor_msgs/LaserScan: beam k points at
// angle_min + k angle_increment in the robot's frame. A return is a finite range in
// (0, range_max); anything else (>= range_max, 0, negative, NaN, inf) is no return.
struct ScanView {
  double angle_min = 0.0;
  double angle_increment = 0.0;
  double range_max = 0.0;
  std::span<const double> ranges;
  bool full_circle = false;  // the last beam is adjacent to the first
};

// Whether `beams` beams `angle_increment` apart go once round (to half a beam), as the simulated
// full-circle sensor lays them out; for ScanView::full_circle.
bool is_full_circle(std::size_t beams, double angle_increment);

struct ScanPerceptionParams {
  double noise_std = 0.01;  // m, the sensor's range noise (1 sigma)
  // Consecutive returns farther apart than max(cluster_gap, cluster_gap_beams r |increment|),
  // plus 3 noise_std, start a new cluster (r the nearer range). 3 beam spacings keep a surface
  // up to acos(1/3) ~ 70 degrees from facing the sensor in one piece.
  double cluster_gap = 0.25;  // m
  double cluster_gap_beams = 3.0;
  // A cluster of fewer returns is a small circle enclosing them (a lone return is still
  // something to avoid); its radius is at least point_radius, and half the beam spacing at that
  // range (how wide the thing may be without the neighbouring beams seeing it).
  int min_points = 2;
  double point_radius = 0.05;  // m
  // Split-and-merge: a chain is split where a point is farther than line_tolerance + 2 noise_std
  // from its chord, and neighbours are merged when their joint line fits within the same.
  double line_tolerance = 0.03;  // m
  // A circle fit is kept when its RMS geometric residual is within circle_tolerance +
  // 1.5 noise_std, its radius within max_circle_radius (larger: taken as a wall) and its radius's
  // standard deviation within max_radius_std and max_relative_radius_std of the radius (larger:
  // an arc too short to tell; the relative bound also catches the tight, wrong curvature that
  // noise can give a short arc, where the linearised deviation is itself too small).
  double circle_tolerance = 0.01;  // m
  double max_circle_radius = 2.0;  // m
  double max_radius_std = 0.1;     // m
  double max_relative_radius_std = 0.25;
};

// Consecutive returns of one surface, in beam order, in the robot's frame.
struct ScanCluster {
  std::vector<Eigen::Vector2d> points;  // m
  std::vector<std::size_t> beams;       // the beam of each point
  bool closed = false;                  // every beam, round a full circle: the chain is a loop
};
std::vector<ScanCluster> cluster_scan(const ScanView& scan, const ScanPerceptionParams& params);

struct CircleFit {
  Circle circle;
  double rms = 0.0;         // m, of the geometric residuals |p - c| - r
  double radius_std = 0.0;  // m, 1 sigma, for a per-point noise max(noise_std, rms)
};
// Nothing for fewer than 3 points, collinear points or a fit that does not converge to a finite
// circle.
std::optional<CircleFit> fit_circle(std::span<const Eigen::Vector2d> points,
                                    double noise_std = 0.0);

// The chain (points in order along a surface) as segments, each a 2-vertex Polygon {a, b}, in
// chain order; a segment's ends are its first and last points projected on its fitted line, and
// neighbours share the end where their lines meet (or their common point if the lines do not
// meet near it). `closed`: the last point is followed by the first. Fewer than 2 points: none.
std::vector<Polygon> split_and_merge(std::span<const Eigen::Vector2d> chain, double tolerance,
                                     bool closed = false);

// One cluster's obstacles, in the cluster's (robot) frame, the sensor at the origin;
// beam_spacing is |angle_increment|.
std::vector<Obstacle> cluster_obstacles(const ScanCluster& cluster, double beam_spacing,
                                        const ScanPerceptionParams& params);

// The whole block: the scan's obstacles in the world frame, the scan taken from `pose`.
std::vector<Obstacle> obstacles_from_scan(const ScanView& scan, const Pose2& pose,
                                          const ScanPerceptionParams& params);

}  // namespace robocoop::behaviours
