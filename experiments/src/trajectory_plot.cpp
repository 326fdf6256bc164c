#include "robocoop/experiments/trajectory_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <optional>
#include <sstream>

#include "robocoop/behaviours/tracking/formation.hpp"

namespace robocoop::experiments {

namespace {

// A qualitative palette readable on white (Okabe-Ito, then Tableau), cycled.
const char* const kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9",
                                "#F0E442", "#000000", "#4E79A7", "#F28E2B", "#59A14F", "#B07AA1"};

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", x);
  return buf;
}

// A chart's curve points, to a tenth of a pixel: enough on screen, and the file stays small.
std::string tenth(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", x);
  return buf;
}

std::string label(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", x);
  return buf;
}

// ---- Fig. 3: errors against time -------------------------------------------------------------

using Track = std::vector<const PoseRow*>;  // one agent's samples in time order

struct ErrorSample {
  double t = 0.0;
  double e = 0.0;  // m
};
using Segment = std::vector<ErrorSample>;

struct ErrorCurve {
  std::size_t agent = 0;
  std::vector<Segment> segments;  // a new one starts where the error is undefined
};

struct ErrorChart {
  std::string id;  // the SVG group's id
  std::string title;
  std::vector<ErrorCurve> curves;
};

constexpr std::size_t kMaxPointsPerCurve = 300;
constexpr double kMinPanelWidth = 600.0;
constexpr double kChartTitleHeight = 30.0;
constexpr double kPlotHeight = 170.0;
constexpr double kLegendRowHeight = 16.0;

// The agent's errors where `error_at` defines them (a finite value), split where it does not.
template <class ErrorAt>
ErrorCurve error_curve(std::size_t agent, const Track& track, ErrorAt error_at) {
  ErrorCurve curve{agent, {}};
  bool open = false;
  for (const PoseRow* p : track) {
    const std::optional<double> e = error_at(*p);
    if (!e || !std::isfinite(*e) || !std::isfinite(p->t)) {
      open = false;
      continue;
    }
    if (!open) curve.segments.emplace_back();
    open = true;
    curve.segments.back().push_back({p->t, *e});
  }
  return curve;
}

std::optional<double> distance_to_reference(const PoseRow& p) {
  if (!p.x_ref || !p.y_ref) return std::nullopt;
  return std::hypot(p.x - *p.x_ref, p.y - *p.y_ref);
}

// One curve per agent whose errors `error_at` defines somewhere and that `keep` accepts.
template <class ErrorAt, class Keep>
std::vector<ErrorCurve> error_curves(const std::vector<Track>& tracks, ErrorAt error_at,
                                     Keep keep) {
  std::vector<ErrorCurve> out;
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    ErrorCurve curve = error_curve(i, tracks[i], error_at);
    if (!curve.segments.empty() && keep(curve)) out.push_back(std::move(curve));
  }
  return out;
}

std::vector<ErrorCurve> tracking_error_curves(const std::vector<Track>& tracks) {
  return error_curves(tracks, distance_to_reference, [](const ErrorCurve&) { return true; });
}

std::optional<double> localisation_error(const PoseRow& p) {
  if (!p.x_est || !p.y_est) return std::nullopt;
  return std::hypot(p.x - *p.x_est, p.y - *p.y_est);
}

// The robots that localise themselves: a ground-truth estimate is the pose, an error of 0
// throughout, and has no curve.
std::vector<ErrorCurve> localisation_error_curves(const std::vector<Track>& tracks) {
  return error_curves(tracks, localisation_error, [](const ErrorCurve& curve) {
    return std::any_of(curve.segments.begin(), curve.segments.end(), [](const Segment& s) {
      return std::any_of(s.begin(), s.end(), [](const ErrorSample& e) { return e.e > 0.0; });
    });
  });
}

double median_interval(const Track& track) {
  std::vector<double> gaps;
  for (std::size_t k = 1; k < track.size(); ++k) gaps.push_back(track[k]->t - track[k - 1]->t);
  if (gaps.empty()) return 0.0;
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  return gaps[gaps.size() / 2];
}

// The sample of `track` nearest in time to `t`, if no farther than `tolerance`.
const PoseRow* sample_nearest(const Track& track, double t, double tolerance) {
  const auto after =
      std::lower_bound(track.begin(), track.end(), t, [](auto* p, double x) { return p->t < x; });
  const PoseRow* best = nullptr;
  if (after != track.end()) best = *after;
  if (after != track.begin() && (!best || t - (*(after - 1))->t < best->t - t)) best = *(after - 1);
  return best && std::abs(best->t - t) <= tolerance ? best : nullptr;
}

// A follower's error is measured against its leader's sample at the same time: the nearest one,
// if closer than half the follower's record interval.
std::vector<ErrorCurve> formation_error_curves(std::span<const PlotAgent> agents,
                                               const std::vector<Track>& tracks) {
  std::vector<ErrorCurve> out;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const std::optional<std::size_t> leader = agents[i].leader;
    if (!leader || *leader >= agents.size() || *leader == i) continue;
    const Track& leader_track = tracks[*leader];
    const double tolerance = 0.5 * median_interval(tracks[i]) + 1e-9;
    ErrorCurve curve = error_curve(i, tracks[i], [&](const PoseRow& p) -> std::optional<double> {
      const PoseRow* l = sample_nearest(leader_track, p.t, tolerance);
      if (!l) return std::nullopt;
      const Eigen::Vector2d slot =
          behaviours::slot_position({l->x, l->y, l->theta}, agents[i].offset);
      return (Eigen::Vector2d(p.x, p.y) - slot).norm();
    });
    if (!curve.segments.empty()) out.push_back(std::move(curve));
  }
  return out;
}

// At most about `budget` samples: the first, the last, and the smallest and the largest error of
// each of equal runs of samples in between, so that peaks survive.
Segment downsampled(const Segment& segment, std::size_t budget) {
  const std::size_t n = segment.size();
  if (n <= budget) return segment;
  const std::size_t buckets = std::max<std::size_t>(1, (budget - 2) / 2);
  std::vector<std::size_t> keep{0};
  const auto by_error = [](const ErrorSample& a, const ErrorSample& b) { return a.e < b.e; };
  for (std::size_t b = 0; b < buckets; ++b) {
    const auto first = segment.begin() + static_cast<std::ptrdiff_t>(b * n / buckets);
    const auto last = segment.begin() + static_cast<std::ptrdiff_t>((b + 1) * n / buckets);
    const auto [lowest, highest] = std::minmax_element(first, last, by_error);
    for (auto it : {std::min(lowest, highest), std::max(lowest, highest)}) {
      const auto k = static_cast<std::size_t>(it - segment.begin());
      if (k != keep.back()) keep.push_back(k);
    }
  }
  if (keep.back() != n - 1) keep.push_back(n - 1);
  Segment out;
  for (std::size_t k : keep) out.push_back(segment[k]);
  return out;
}

ErrorCurve downsampled(const ErrorCurve& curve) {
  std::size_t total = 0;
  for (const Segment& s : curve.segments) total += s.size();
  ErrorCurve out{curve.agent, {}};
  for (const Segment& s : curve.segments)
    out.segments.push_back(
        downsampled(s, std::max<std::size_t>(4, kMaxPointsPerCurve * s.size() / total)));
  return out;
}

std::vector<ErrorChart> error_charts(std::span<const PlotAgent> agents,
                                     const std::vector<Track>& tracks) {
  std::vector<ErrorChart> charts;
  const auto add = [&](std::string id, std::string title, std::vector<ErrorCurve> curves) {
    if (curves.empty()) return;
    for (ErrorCurve& c : curves) c = downsampled(c);
    charts.push_back({std::move(id), std::move(title), std::move(curves)});
  };
  add("tracking-error", "Tracking error: distance from each robot to its reference point (m)",
      tracking_error_curves(tracks));
  add("formation-error", "Formation error: distance from each follower to its slot (m)",
      formation_error_curves(agents, tracks));
  add("localisation-error", "Localisation error: distance from each robot to its own estimate (m)",
      localisation_error_curves(tracks));
  return charts;
}

// A round tick step (1, 2, 2.5 or 5 times a power of ten) giving about `target` ticks on `range`.
double nice_step(double range, double target) {
  const double raw = range / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0})
    if (m * magnitude >= raw * (1 - 1e-9)) return m * magnitude;
  return 10.0 * magnitude;
}

std::vector<double> ticks(double lo, double hi, double step) {
  std::vector<double> out;
  for (double k = std::ceil(lo / step - 1e-9); k <= std::floor(hi / step + 1e-9); ++k)
    out.push_back(k * step + 0.0);
  return out;
}

// A chart's plot area and the data range it shows.
struct ChartFrame {
  double left = 0.0, top = 0.0, width = 0.0, height = 0.0;  // px
  double t0 = 0.0, t1 = 1.0;                                // s
  double e_max = 1.0;                                       // m
  double t_step = 1.0, e_step = 1.0;
  double x(double t) const { return left + (t - t0) / (t1 - t0) * width; }
  double y(double e) const { return top + (1.0 - e / e_max) * height; }
  double bottom() const { return top + height; }
};

double largest_error(const ErrorChart& chart) {
  double out = 0.0;
  for (const ErrorCurve& c : chart.curves)
    for (const Segment& s : c.segments)
      for (const ErrorSample& p : s) out = std::max(out, p.e);
  return out;
}

// The error axis starts at 0 and ends at the first tick 5 % above the largest error (1 cm at
// least, so that a chart of zeros stays readable).
void fit_error_axis(ChartFrame& frame, double largest) {
  const double top = std::max(1.05 * largest, 0.01);
  frame.e_step = nice_step(top, 4.0);
  frame.e_max = frame.e_step * std::max(1.0, std::ceil(top / frame.e_step - 1e-9));
}

void draw_chart_axes(std::ostringstream& s, const ChartFrame& f) {
  s << "<g stroke=\"#eeeeee\" stroke-width=\"1\">\n";
  for (double t : ticks(f.t0, f.t1, f.t_step))
    s << "<line x1=\"" << num(f.x(t)) << "\" y1=\"" << num(f.top) << "\" x2=\"" << num(f.x(t))
      << "\" y2=\"" << num(f.bottom()) << "\"/>\n";
  for (double e : ticks(0.0, f.e_max, f.e_step))
    s << "<line x1=\"" << num(f.left) << "\" y1=\"" << num(f.y(e)) << "\" x2=\""
      << num(f.left + f.width) << "\" y2=\"" << num(f.y(e)) << "\"/>\n";
  s << "</g>\n<rect x=\"" << num(f.left) << "\" y=\"" << num(f.top) << "\" width=\"" << num(f.width)
    << "\" height=\"" << num(f.height)
    << "\" fill=\"none\" stroke=\"#333333\" stroke-width=\"1\"/>\n";
  s << "<g fill=\"#666666\" font-size=\"10\">\n";
  for (double t : ticks(f.t0, f.t1, f.t_step))
    s << "<text class=\"t-tick\" x=\"" << num(f.x(t)) << "\" y=\"" << num(f.bottom() + 14)
      << "\" text-anchor=\"middle\">" << label(t) << "</text>\n";
  for (double e : ticks(0.0, f.e_max, f.e_step))
    s << "<text class=\"e-tick\" x=\"" << num(f.left - 6) << "\" y=\"" << num(f.y(e))
      << "\" dy=\"4\" text-anchor=\"end\">" << label(e) << "</text>\n";
  s << "</g>\n<text x=\"" << num(f.left + f.width / 2) << "\" y=\"" << num(f.bottom() + 30)
    << "\" text-anchor=\"middle\" fill=\"#333333\">time (s)</text>\n";
  const double mid = f.top + f.height / 2;
  s << "<text x=\"" << num(f.left - 36) << "\" y=\"" << num(mid) << "\" transform=\"rotate(-90 "
    << num(f.left - 36) << " " << num(mid)
    << ")\" text-anchor=\"middle\" fill=\"#333333\">error (m)</text>\n";
}

void draw_error_curves(std::ostringstream& s, const ChartFrame& f, const ErrorChart& chart,
                       std::span<const PlotAgent> agents) {
  const double stroke = agents.size() > 40 ? 1.0 : 1.5;
  for (const ErrorCurve& c : chart.curves) {
    for (const Segment& segment : c.segments) {
      s << "<polyline class=\"error-curve\" fill=\"none\" stroke=\""
        << kColours[c.agent % std::size(kColours)] << "\" stroke-width=\"" << label(stroke)
        << "\" points=\"";
      for (const ErrorSample& p : segment) s << tenth(f.x(p.t)) << "," << tenth(f.y(p.e)) << " ";
      s << "\"><title>" << escape(agents[c.agent].id) << "</title></polyline>\n";
    }
  }
}

// One entry per curve (a line in the robot's colour and its id), in rows; returns their height.
double draw_legend(std::ostringstream& s, const ErrorChart& chart,
                   std::span<const PlotAgent> agents, double left, double top, double width) {
  double x = left, y = top;
  for (const ErrorCurve& c : chart.curves) {
    const std::string& id = agents[c.agent].id;
    const double entry_width = 34.0 + 7.0 * static_cast<double>(id.size());
    if (x > left && x + entry_width > left + width) {
      x = left;
      y += kLegendRowHeight;
    }
    s << "<g class=\"legend-entry\"><line x1=\"" << num(x) << "\" y1=\"" << num(y - 4) << "\" x2=\""
      << num(x + 20) << "\" y2=\"" << num(y - 4) << "\" stroke=\""
      << kColours[c.agent % std::size(kColours)] << "\" stroke-width=\"2\"/><text x=\""
      << num(x + 24) << "\" y=\"" << num(y) << "\">" << escape(id) << "</text></g>\n";
    x += entry_width;
  }
  return y - top + kLegendRowHeight;
}

// One chart with its title, axes, curves and legend, from `top`; returns its height.
double draw_error_chart(std::ostringstream& s, const ErrorChart& chart,
                        std::span<const PlotAgent> agents, ChartFrame frame, double top) {
  frame.top = top + kChartTitleHeight;
  fit_error_axis(frame, largest_error(chart));
  s << "<g id=\"" << chart.id << "\">\n<text x=\"" << num(frame.left) << "\" y=\"" << num(top + 16)
    << "\" font-size=\"14\">" << escape(chart.title) << "</text>\n";
  draw_chart_axes(s, frame);
  draw_error_curves(s, frame, chart, agents);
  const double legend_top = frame.bottom() + 48;
  const double legend = draw_legend(s, chart, agents, frame.left, legend_top, frame.width);
  s << "</g>\n";
  return legend_top - top + legend;
}

struct ErrorPanel {
  std::string svg;
  double width = 0.0, height = 0.0;  // px; 0 when there is nothing to plot
};

// The charts stacked from `top`, sharing the time axis of all the samples.
ErrorPanel error_panel(const std::vector<ErrorChart>& charts, std::span<const PlotAgent> agents,
                       std::span<const PoseRow> poses, double top, double map_width,
                       double margin) {
  if (charts.empty()) return {};
  ChartFrame frame;
  frame.left = margin;
  frame.width = std::max(map_width, kMinPanelWidth) - 2 * margin;
  frame.height = kPlotHeight;
  frame.t0 = INFINITY;
  frame.t1 = -INFINITY;
  for (const PoseRow& p : poses) {
    if (!std::isfinite(p.t)) continue;
    frame.t0 = std::min(frame.t0, p.t);
    frame.t1 = std::max(frame.t1, p.t);
  }
  if (!(frame.t1 - frame.t0 > 1e-9)) frame.t1 = frame.t0 + 1.0;
  frame.t_step = nice_step(frame.t1 - frame.t0, 8.0);
  std::ostringstream s;
  double y = top;
  for (const ErrorChart& chart : charts) y += draw_error_chart(s, chart, agents, frame, y) + 12;
  return {s.str(), frame.width + 2 * margin, y - top};
}

}  // namespace

std::vector<PlotAgent> plot_agents(const Scenario& sc) {
  std::vector<PlotAgent> out;
  for (const AgentSpec& a : sc.agents)
    out.push_back({a.id, sc.families[a.family].robot.radius, a.goal, a.leader, a.offset});
  return out;
}

std::string trajectory_svg(const std::string& title, const environment::WorldSpec& world,
                           std::span<const PlotAgent> agents, std::span<const PoseRow> poses) {
  // Per agent, samples in time order.
  std::vector<Track> track(agents.size());
  for (const PoseRow& p : poses)
    if (p.agent < agents.size()) track[p.agent].push_back(&p);
  for (auto& t : track)
    std::stable_sort(t.begin(), t.end(), [](auto* a, auto* b) { return a->t < b->t; });

  // The view: everything drawn, with a margin, never beyond the world's bounds.
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  const auto grow = [&](const Eigen::Vector2d& p, double r) {
    lo = lo.cwiseMin(p - Eigen::Vector2d(r, r));
    hi = hi.cwiseMax(p + Eigen::Vector2d(r, r));
  };
  for (const PoseRow& p : poses) grow({p.x, p.y}, 0.5);
  for (const PlotAgent& a : agents)
    if (a.goal) grow(*a.goal, 0.5);
  for (const environment::Obstacle& o : world.obstacles) {
    const environment::Box b =
        std::visit([](const auto& s) { return environment::bounding_box(s); }, o.shape);
    grow(b.min, 0.3);
    grow(b.max, 0.3);
  }
  for (const environment::Landmark& l : world.landmarks) grow(l.position.head<2>(), 0.8);
  if (!(lo.x() <= hi.x())) {
    lo = world.bounds.min;
    hi = world.bounds.max;
  }
  lo = lo.cwiseMax(world.bounds.min);
  hi = hi.cwiseMin(world.bounds.max);
  const double span = std::max(hi.x() - lo.x(), hi.y() - lo.y());
  const double width_px = 900.0, margin = 50.0;
  const double scale = (width_px - 2 * margin) / std::max(span, 1e-6);
  const double w = (hi.x() - lo.x()) * scale + 2 * margin;
  const double h = (hi.y() - lo.y()) * scale + 2 * margin + 30.0;
  const auto px = [&](double x) { return margin + (x - lo.x()) * scale; };
  const auto py = [&](double y) { return 30.0 + margin + (hi.y() - y) * scale; };
  const auto X = [&](double x) { return num(px(x)); };
  const auto Y = [&](double y) { return num(py(y)); };
  const auto L = [&](double d) { return num(d * scale); };

  // Fig. 3 below the map, when there is something to plot.
  const ErrorPanel panel = error_panel(error_charts(agents, track), agents, poses, h, w, margin);
  const double total_w = std::max(w, panel.width), total_h = h + panel.height;

  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(total_w) << "\" height=\""
    << num(total_h) << "\" viewBox=\"0 0 " << num(total_w) << " " << num(total_h)
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s << "<title>" << escape(title)
    << "</title>\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  // With the panel, the map is clipped to its own area (the world's bounds may extend beyond it).
  if (!panel.svg.empty())
    s << "<clipPath id=\"map-area\"><rect width=\"" << num(w) << "\" height=\"" << num(h)
      << "\"/></clipPath>\n<g clip-path=\"url(#map-area)\">\n";
  s << "<text x=\"" << num(margin) << "\" y=\"24\" font-size=\"16\">" << escape(title)
    << "</text>\n";

  // Grid every metre (or every 5 m on big worlds), with axis labels.
  const double step = span > 40 ? 5.0 : 1.0;
  s << "<g stroke=\"#eeeeee\" stroke-width=\"1\">\n";
  for (double x = std::ceil(lo.x() / step) * step; x <= hi.x(); x += step)
    s << "<line x1=\"" << X(x) << "\" y1=\"" << Y(lo.y()) << "\" x2=\"" << X(x) << "\" y2=\""
      << Y(hi.y()) << "\"/>\n";
  for (double y = std::ceil(lo.y() / step) * step; y <= hi.y(); y += step)
    s << "<line x1=\"" << X(lo.x()) << "\" y1=\"" << Y(y) << "\" x2=\"" << X(hi.x()) << "\" y2=\""
      << Y(y) << "\"/>\n";
  s << "</g>\n<g fill=\"#666666\" font-size=\"10\">\n";
  const double label_step = step * std::max(1.0, std::ceil(span / step / 10.0));
  for (double x = std::ceil(lo.x() / label_step) * label_step; x <= hi.x(); x += label_step)
    s << "<text x=\"" << X(x) << "\" y=\"" << num(30.0 + margin + (hi.y() - lo.y()) * scale + 14)
      << "\" text-anchor=\"middle\">" << label(x + 0.0) << "</text>\n";
  for (double y = std::ceil(lo.y() / label_step) * label_step; y <= hi.y(); y += label_step)
    s << "<text x=\"" << num(margin - 6) << "\" y=\"" << Y(y) << "\" text-anchor=\"end\">"
      << label(y + 0.0) << "</text>\n";
  s << "</g>\n";
  s << "<rect x=\"" << X(world.bounds.min.x()) << "\" y=\"" << Y(world.bounds.max.y())
    << "\" width=\"" << L(world.bounds.max.x() - world.bounds.min.x()) << "\" height=\""
    << L(world.bounds.max.y() - world.bounds.min.y())
    << "\" fill=\"none\" stroke=\"#333333\" stroke-width=\"2\"/>\n";

  // Obstacles.
  s << "<g fill=\"#bbbbbb\" stroke=\"#555555\" stroke-width=\"1\">\n";
  for (const environment::Obstacle& o : world.obstacles) {
    if (const auto* c = std::get_if<environment::Circle>(&o.shape)) {
      s << "<circle cx=\"" << X(c->center.x()) << "\" cy=\"" << Y(c->center.y()) << "\" r=\""
        << L(c->radius) << "\"><title>" << escape(o.id) << "</title></circle>\n";
    } else {
      s << "<polygon points=\"";
      for (const auto& v : std::get<environment::Polygon>(o.shape).vertices)
        s << X(v.x()) << "," << Y(v.y()) << " ";
      s << "\"><title>" << escape(o.id) << "</title></polygon>\n";
    }
  }
  s << "</g>\n";
  for (const environment::Landmark& l : world.landmarks) {
    const double x = l.position.x(), y = l.position.y(), r = 8.0;
    s << "<polygon points=\"" << X(x) << "," << num(py(y) - r) << " " << num(px(x) - r) << ","
      << num(py(y) + r) << " " << num(px(x) + r) << "," << num(py(y) + r)
      << "\" fill=\"#FFD700\" stroke=\"#8B7500\"/>\n<text x=\"" << num(px(x) + 10) << "\" y=\""
      << Y(y) << "\">" << escape(l.id) << "</text>\n";
  }

  // Footprints every `every` seconds, so that the formation's shape can be read.
  double t_end = 0.0;
  for (const PoseRow& p : poses) t_end = std::max(t_end, p.t);
  const double every = t_end > 0 ? std::max(1.0, std::round(t_end / 8.0)) : 1.0;
  const auto footprint_times = [&](const std::vector<const PoseRow*>& t) {
    std::vector<const PoseRow*> out;
    double next = 0.0;
    for (const PoseRow* p : t) {
      if (p->t + 1e-9 >= next) {
        out.push_back(p);
        next = p->t + every;
      }
    }
    if (!t.empty() && (out.empty() || out.back() != t.back())) out.push_back(t.back());
    return out;
  };

  // Formation lines between a follower and its leader at the footprint times.
  s << "<g stroke=\"#888888\" stroke-width=\"1\" stroke-dasharray=\"4 3\">\n";
  for (std::size_t i = 0; i < agents.size(); ++i) {
    if (!agents[i].leader || *agents[i].leader >= agents.size()) continue;
    const auto& lt = track[*agents[i].leader];
    for (const PoseRow* p : footprint_times(track[i])) {
      auto it = std::find_if(lt.begin(), lt.end(),
                             [&](const PoseRow* q) { return std::abs(q->t - p->t) < 1e-6; });
      if (it == lt.end()) continue;
      s << "<line x1=\"" << X(p->x) << "\" y1=\"" << Y(p->y) << "\" x2=\"" << X((*it)->x)
        << "\" y2=\"" << Y((*it)->y) << "\"/>\n";
    }
  }
  s << "</g>\n";

  const bool many = agents.size() > 40;
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const char* colour = kColours[i % std::size(kColours)];
    const auto& t = track[i];
    if (agents[i].goal) {
      const double gx = agents[i].goal->x(), gy = agents[i].goal->y(), d = 0.15;
      s << "<path d=\"M" << X(gx - d) << "," << Y(gy - d) << "L" << X(gx + d) << "," << Y(gy + d)
        << "M" << X(gx - d) << "," << Y(gy + d) << "L" << X(gx + d) << "," << Y(gy - d)
        << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/>\n";
    }
    if (t.empty()) continue;
    s << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << (many ? 1 : 2)
      << "\" points=\"";
    for (const PoseRow* p : t) s << X(p->x) << "," << Y(p->y) << " ";
    s << "\"><title>" << escape(agents[i].id) << "</title></polyline>\n";
    if (!many) {
      for (const PoseRow* p : footprint_times(t)) {
        const double r = agents[i].radius;
        s << "<circle cx=\"" << X(p->x) << "\" cy=\"" << Y(p->y) << "\" r=\"" << L(r)
          << "\" fill=\"" << colour << "\" fill-opacity=\"0.15\" stroke=\"" << colour << "\"/>\n";
        s << "<line x1=\"" << X(p->x) << "\" y1=\"" << Y(p->y) << "\" x2=\""
          << X(p->x + r * std::cos(p->theta)) << "\" y2=\"" << Y(p->y + r * std::sin(p->theta))
          << "\" stroke=\"" << colour << "\" stroke-width=\"2\"/>\n";
      }
      s << "<text x=\"" << num(px(t.front()->x) + 8) << "\" y=\"" << num(py(t.front()->y) - 8)
        << "\" fill=\"" << colour << "\">" << escape(agents[i].id) << "</text>\n";
    }
  }
  s << "<text x=\"" << num(w - margin)
    << "\" y=\"24\" text-anchor=\"end\" fill=\"#666666\">footprints every " << label(every)
    << " s; dashed: formation links; x: goals</text>\n";
  if (!panel.svg.empty()) s << "</g>\n" << panel.svg;
  s << "</svg>\n";
  return s.str();
}

}  // namespace robocoop::experiments
