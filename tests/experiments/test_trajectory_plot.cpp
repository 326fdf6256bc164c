// `run --svg`'s error panel (the seed's Fig. 3), from synthetic samples: a tracking curve per
// robot with a reference, a formation curve per follower, the values they draw, gaps, the
// downsampling of long runs, and well-formed output.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "robocoop/experiments/trajectory_plot.hpp"

namespace robocoop::experiments {
namespace {

constexpr double kDt = 0.1;

PoseRow pose(double t, std::uint32_t agent, double x, double y, double theta = 0.0) {
  PoseRow p;
  p.t = t;
  p.agent = agent;
  p.x = x;
  p.y = y;
  p.theta = theta;
  return p;
}

void set_reference(PoseRow& p, double x_ref, double y_ref) {
  p.x_ref = x_ref;
  p.y_ref = y_ref;
}

// A leader driving along a circle, its heading turning with it, at the sample times.
PoseRow leader_pose(int k, std::uint32_t agent = 0) {
  const double t = k * kDt, a = 0.1 * t;
  return pose(t, agent, 5.0 * std::sin(a), 5.0 - 5.0 * std::cos(a), a);
}

// The follower's pose exactly on its slot `offset` (in the leader's frame) behind `leader`.
PoseRow on_slot(const PoseRow& leader, std::uint32_t agent, const Eigen::Vector2d& offset) {
  const double c = std::cos(leader.theta), s = std::sin(leader.theta);
  return pose(leader.t, agent, leader.x + c * offset.x() - s * offset.y(),
              leader.y + s * offset.x() + c * offset.y(), leader.theta);
}

PlotAgent robot(const std::string& id) {
  PlotAgent a;
  a.id = id;
  return a;
}

PlotAgent follower(const std::string& id, std::size_t leader,
                   const Eigen::Vector2d& offset = Eigen::Vector2d::Zero()) {
  PlotAgent a = robot(id);
  a.leader = leader;
  a.offset = offset;
  return a;
}

std::string svg_of(const std::vector<PlotAgent>& agents, const std::vector<PoseRow>& poses) {
  environment::WorldSpec world;
  world.bounds = {Eigen::Vector2d(-10, -10), Eigen::Vector2d(20, 20)};
  return trajectory_svg("test", world, agents, poses);
}

std::size_t count(const std::string& s, const std::string& what) {
  std::size_t n = 0;
  for (auto at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

// The text of the group `<g id="...">`, up to its matching `</g>`; empty if there is none.
std::string group(const std::string& svg, const std::string& id) {
  const auto begin = svg.find("<g id=\"" + id + "\">");
  if (begin == std::string::npos) return "";
  int depth = 0;
  for (auto at = begin; at < svg.size(); ++at) {
    if (svg.compare(at, 3, "<g ") == 0 || svg.compare(at, 3, "<g>") == 0) ++depth;
    if (svg.compare(at, 4, "</g>") == 0 && --depth == 0) return svg.substr(begin, at + 4 - begin);
  }
  ADD_FAILURE() << "unterminated group " << id;
  return "";
}

struct Curve {
  std::string robot;
  std::vector<double> ys;  // px
};

// The text between `open` (from `at`) and the next `close`; `at` moves past it.
std::string between(const std::string& s, std::size_t& at, const std::string& open,
                    const std::string& close) {
  const auto begin = s.find(open, at);
  if (begin == std::string::npos) return at = std::string::npos, "";
  const auto end = s.find(close, begin + open.size());
  if (end == std::string::npos) return at = std::string::npos, "";
  at = end + close.size();
  return s.substr(begin + open.size(), end - begin - open.size());
}

// The error curves, parsed by hand (std::regex overflows its stack on long point lists).
std::vector<Curve> curves(const std::string& chart) {
  std::vector<Curve> out;
  for (std::size_t at = 0;;) {
    const std::string element =
        between(chart, at, "<polyline class=\"error-curve\"", "</polyline>");
    if (at == std::string::npos) return out;
    std::size_t in = 0;
    std::istringstream points(between(element, in, "points=\"", "\""));
    Curve c{between(element, in, "<title>", "</title>"), {}};
    double x = 0.0, y = 0.0;
    char comma = 0;
    while (points >> x >> comma >> y) c.ys.push_back(y);
    out.push_back(std::move(c));
  }
}

std::vector<std::string> robots(const std::vector<Curve>& cs) {
  std::vector<std::string> out;
  for (const Curve& c : cs) out.push_back(c.robot);
  return out;
}

// The chart's error axis, read from its tick labels: metres at a pixel row.
struct ErrorAxis {
  double y0 = 0.0, e0 = 0.0, metres_per_px = 0.0;
  double error_at(double y) const { return e0 + (y - y0) * metres_per_px; }
};

ErrorAxis error_axis(const std::string& chart) {
  static const std::regex kTick("<text class=\"e-tick\" x=\"[^\"]*\" y=\"([^\"]*)\"[^>]*>([^<]*)<");
  std::map<double, double> tick;  // value -> px
  for (std::sregex_iterator it(chart.begin(), chart.end(), kTick), end; it != end; ++it)
    tick[std::stod((*it)[2])] = std::stod((*it)[1]);
  EXPECT_GE(tick.size(), 2u) << chart;
  if (tick.size() < 2) return {};
  const auto [e0, y0] = *tick.begin();
  const auto [e1, y1] = *tick.rbegin();
  EXPECT_EQ(e0, 0.0) << "the error axis starts at 0";
  return {y0, e0, (e1 - e0) / (y1 - y0)};
}

std::vector<double> errors(const std::string& chart, const Curve& c) {
  const ErrorAxis axis = error_axis(chart);
  std::vector<double> out;
  for (double y : c.ys) out.push_back(axis.error_at(y));
  return out;
}

TEST(TrajectoryPlotErrors, TrackingChartHasOneCurvePerRobotWithAReference) {
  const std::vector<PlotAgent> agents = {robot("R1"), robot("R2"), robot("R3")};
  std::vector<PoseRow> poses;
  for (int k = 0; k <= 100; ++k) {
    for (std::uint32_t i = 0; i < 3; ++i) {
      PoseRow p = pose(k * kDt, i, 0.1 * k, 2.0 * i);
      if (i != 1) set_reference(p, p.x + 0.1, p.y);  // R2 tracks nothing
      poses.push_back(p);
    }
  }
  const std::string svg = svg_of(agents, poses);
  const std::string chart = group(svg, "tracking-error");
  ASSERT_FALSE(chart.empty()) << svg;
  EXPECT_EQ(robots(curves(chart)), (std::vector<std::string>{"R1", "R3"}));
  EXPECT_EQ(count(chart, "class=\"legend-entry\""), 2u);
  EXPECT_NE(chart.find(">R1</text>"), std::string::npos) << "legend entry for R1";
  EXPECT_NE(chart.find("(m)"), std::string::npos) << "units";
  EXPECT_NE(chart.find("time (s)"), std::string::npos);
  EXPECT_EQ(group(svg, "formation-error"), "") << "no robot has a leader";
}

TEST(TrajectoryPlotErrors, LocalisationChartShowsOnlyRobotsThatEstimateTheirPose) {
  // R1 on ground truth (its estimate is its pose), R2 estimating 0.5 m off once it has an
  // estimate (none for the first second), R3 with no estimate at all.
  const std::vector<PlotAgent> agents = {robot("R1"), robot("R2"), robot("R3")};
  std::vector<PoseRow> poses;
  for (int k = 0; k <= 200; ++k) {
    for (std::uint32_t i = 0; i < 3; ++i) {
      PoseRow p = pose(k * kDt, i, 0.05 * k, 2.0 * i);
      if (i == 0) p.x_est = p.x, p.y_est = p.y, p.theta_est = p.theta;
      if (i == 1 && p.t >= 1.0) p.x_est = p.x + 0.3, p.y_est = p.y + 0.4, p.theta_est = p.theta;
      poses.push_back(p);
    }
  }
  const std::string svg = svg_of(agents, poses);
  const std::string chart = group(svg, "localisation-error");
  ASSERT_FALSE(chart.empty()) << svg;
  const std::vector<Curve> cs = curves(chart);
  ASSERT_EQ(robots(cs), (std::vector<std::string>{"R2"}));
  for (double e : errors(chart, cs[0])) EXPECT_NEAR(e, 0.5, 1e-3);
  // Without any robot estimating, no chart.
  for (PoseRow& p : poses) p.x_est = p.x, p.y_est = p.y;
  EXPECT_EQ(group(svg_of(agents, poses), "localisation-error"), "");
}

TEST(TrajectoryPlotErrors, ConstantOffsetFromTheReferenceIsDrawnAtThatDistance) {
  const std::vector<PlotAgent> agents = {robot("R1")};
  std::vector<PoseRow> poses;
  for (int k = 0; k <= 200; ++k) {
    PoseRow p = pose(k * kDt, 0, 0.05 * k, 1.0);
    set_reference(p, p.x + 0.18, p.y - 0.24);  // 0.3 m away
    poses.push_back(p);
  }
  const std::string chart = group(svg_of(agents, poses), "tracking-error");
  const std::vector<Curve> cs = curves(chart);
  ASSERT_EQ(cs.size(), 1u) << chart;
  ASSERT_EQ(cs[0].ys.size(), poses.size()) << "short runs are drawn in full";
  for (double e : errors(chart, cs[0])) EXPECT_NEAR(e, 0.3, 1e-3);
}

TEST(TrajectoryPlotErrors, FollowerOnItsSlotIsDrawnAtZeroAndOnlyFollowersHaveCurves) {
  const Eigen::Vector2d slot(-1.0, 0.5);
  const std::vector<PlotAgent> agents = {robot("L"), follower("F1", 0, slot), follower("F2", 0)};
  std::vector<PoseRow> poses;
  for (int k = 0; k <= 300; ++k) {
    const PoseRow l = leader_pose(k);
    poses.push_back(l);
    poses.push_back(on_slot(l, 1, slot));
    // F2's slot is the leader's own position; it stays 0.4 m to the leader's left.
    poses.push_back(on_slot(l, 2, Eigen::Vector2d(0.0, 0.4)));
  }
  const std::string svg = svg_of(agents, poses);
  const std::string chart = group(svg, "formation-error");
  ASSERT_FALSE(chart.empty()) << svg;
  const std::vector<Curve> cs = curves(chart);
  ASSERT_EQ(robots(cs), (std::vector<std::string>{"F1", "F2"}));
  for (double e : errors(chart, cs[0])) EXPECT_NEAR(e, 0.0, 1e-3);
  for (double e : errors(chart, cs[1])) EXPECT_NEAR(e, 0.4, 1e-3);
  EXPECT_EQ(group(svg, "tracking-error"), "") << "no sample has a reference";
}

TEST(TrajectoryPlotErrors, FollowerIsMatchedWithTheLeaderSampleNearestInTime) {
  const Eigen::Vector2d slot(-1.0, -1.0);
  const std::vector<PlotAgent> agents = {robot("L"), follower("F", 0, slot)};
  std::vector<PoseRow> poses;
  for (int k = 0; k <= 100; ++k) {
    PoseRow l = leader_pose(k);
    PoseRow f = on_slot(l, 1, slot);
    l.t += 1e-4;  // recorded a little later, as if by another clock
    poses.push_back(f);
    poses.push_back(l);
  }
  const std::string chart = group(svg_of(agents, poses), "formation-error");
  const std::vector<Curve> cs = curves(chart);
  ASSERT_EQ(cs.size(), 1u) << chart;
  EXPECT_EQ(cs[0].ys.size(), 101u);
  for (double e : errors(chart, cs[0])) EXPECT_NEAR(e, 0.0, 2e-3);
}

TEST(TrajectoryPlotErrors, MissingReferencesSplitTheCurve) {
  const std::vector<PlotAgent> agents = {robot("R1")};
  std::vector<PoseRow> poses;
  for (int k = 0; k <= 100; ++k) {
    PoseRow p = pose(k * kDt, 0, 0.1 * k, 0.0);
    if (k < 40 || k > 60) set_reference(p, p.x, p.y + 0.2);
    poses.push_back(p);
  }
  const std::vector<Curve> cs = curves(group(svg_of(agents, poses), "tracking-error"));
  ASSERT_EQ(cs.size(), 2u);
  EXPECT_EQ(cs[0].ys.size(), 40u);
  EXPECT_EQ(cs[1].ys.size(), 40u);
}

TEST(TrajectoryPlotErrors, NothingToPlotLeavesTheMapAlone) {
  const std::vector<PlotAgent> agents = {robot("R1"), robot("R2")};
  std::vector<PoseRow> poses;
  for (int k = 0; k <= 50; ++k)
    for (std::uint32_t i = 0; i < 2; ++i) poses.push_back(pose(k * kDt, i, 0.1 * k, i));
  const std::string svg = svg_of(agents, poses);
  EXPECT_EQ(count(svg, "error-curve"), 0u);
  EXPECT_EQ(group(svg, "tracking-error"), "");
  EXPECT_EQ(group(svg, "formation-error"), "");
  EXPECT_EQ(count(svg, "<polyline"), 2u) << "the two trajectories";
}

TEST(TrajectoryPlotErrors, PanelIsBelowTheMapAndEnlargesTheDrawing) {
  const std::vector<PlotAgent> agents = {robot("R1")};
  std::vector<PoseRow> without, with;
  for (int k = 0; k <= 50; ++k) {
    PoseRow p = pose(k * kDt, 0, 0.1 * k, 0.0);
    without.push_back(p);
    set_reference(p, p.x, 0.1);
    with.push_back(p);
  }
  const auto height = [](const std::string& svg) {
    std::smatch m;
    EXPECT_TRUE(std::regex_search(svg, m, std::regex("<svg [^>]*height=\"([0-9.]+)\"")));
    return m.empty() ? 0.0 : std::stod(m[1]);
  };
  const double map_height = height(svg_of(agents, without));
  const std::string svg = svg_of(agents, with);
  EXPECT_GT(height(svg), map_height + 200);
  const std::string chart = group(svg, "tracking-error");
  const ErrorAxis axis = error_axis(chart);
  EXPECT_GT(axis.y0, map_height) << "the zero line is below the map";
  EXPECT_LT(axis.y0, height(svg));
}

TEST(TrajectoryPlotErrors, LongRunsAreDownsampledKeepingPeaks) {
  const std::vector<PlotAgent> agents = {robot("R1")};
  std::vector<PoseRow> poses;
  const int n = 20000;
  for (int k = 0; k <= n; ++k) {
    PoseRow p = pose(k * 0.01, 0, 0.001 * k, 0.0);
    const double e = k == 12345 ? 0.9 : 0.1 + 0.05 * std::sin(0.01 * k);  // one spike
    set_reference(p, p.x, e);
    poses.push_back(p);
  }
  const std::string chart = group(svg_of(agents, poses), "tracking-error");
  const std::vector<Curve> cs = curves(chart);
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_LE(cs[0].ys.size(), 310u);
  EXPECT_GE(cs[0].ys.size(), 100u);
  const std::vector<double> es = errors(chart, cs[0]);
  EXPECT_NEAR(*std::max_element(es.begin(), es.end()), 0.9, 2e-3) << "the spike survives";
  EXPECT_NEAR(*std::min_element(es.begin(), es.end()), 0.05, 2e-3);
}

TEST(TrajectoryPlotErrors, OutputIsWellFormed) {
  const Eigen::Vector2d slot(-1.0, 1.0);
  std::vector<PlotAgent> agents = {robot("R<1>"), follower("R&2", 0, slot),
                                   follower("R3", 7)};  // R3: no such leader
  agents[0].goal = Eigen::Vector2d(5, 5);
  std::vector<PoseRow> poses;
  for (int k = 0; k <= 100; ++k) {
    PoseRow l = leader_pose(k);
    set_reference(l, l.x + 0.01 * k, l.y);
    PoseRow f = on_slot(l, 1, slot);
    f.x += 0.2;
    PoseRow r3 = pose(k * kDt, 2, 3.0, 3.0);
    set_reference(r3, NAN, 3.0);  // an undefined error is left out
    poses.insert(poses.end(), {l, f, r3});
  }
  const std::string svg = svg_of(agents, poses);
  EXPECT_EQ(count(svg, "<svg"), 1u);
  EXPECT_EQ(count(svg, "</svg>"), 1u);
  EXPECT_EQ(svg.rfind("</svg>\n"), svg.size() - 7);
  EXPECT_EQ(count(svg, "<g"), count(svg, "</g>"));
  EXPECT_EQ(count(svg, "<text"), count(svg, "</text>"));
  EXPECT_EQ(count(svg, "<polyline"), count(svg, "</polyline>"));
  EXPECT_FALSE(std::regex_search(svg, std::regex("(^|[^a-z])-?(nan|inf)", std::regex::icase)));
  EXPECT_EQ(count(svg, "R<1>"), 0u);
  EXPECT_NE(svg.find("R&amp;2"), std::string::npos);
  EXPECT_EQ(robots(curves(group(svg, "tracking-error"))), (std::vector<std::string>{"R&lt;1&gt;"}));
  EXPECT_EQ(robots(curves(group(svg, "formation-error"))), (std::vector<std::string>{"R&amp;2"}));
}

}  // namespace
}  // namespace robocoop::experiments
