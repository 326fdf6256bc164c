#include "robocoop/experiments/sweep_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace robocoop::experiments {

namespace {

constexpr double kPanelW = 300, kPanelH = 190, kMargin = 46, kColumns = 3;
const char* const kColours[] = {"#1f77b4", "#d95f02", "#1b9e77", "#7570b3",
                                "#e7298a", "#66a61e", "#e6ab02", "#a6761d"};

nlohmann::json params_of(const SweepPoint& p) {
  nlohmann::json j = nlohmann::json::parse(p.params, nullptr, false);
  return j.is_object() ? j : nlohmann::json::object();
}

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", x);
  return b;
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s)
    o += c == '<' ? "&lt;" : c == '>' ? "&gt;" : c == '&' ? "&amp;" : std::string(1, c);
  return o;
}

// The other parameters' values, as the series' label.
std::string others_label(const nlohmann::json& params, const std::string& parameter) {
  std::string label;
  for (const auto& [k, v] : params.items()) {
    if (k == parameter) continue;
    label += (label.empty() ? "" : ", ") + k + " = " + v.dump();
  }
  return label.empty() ? "all runs" : label;
}

}  // namespace

std::vector<std::string> swept_numeric_parameters(const std::vector<SweepPoint>& points) {
  std::map<std::string, std::set<double>> values;
  std::set<std::string> not_numeric;
  for (const SweepPoint& p : points) {
    const nlohmann::json params = params_of(p);  // alive through the loop (items() refers to it)
    for (const auto& [k, v] : params.items()) {
      if (v.is_number())
        values[k].insert(v.get<double>());
      else
        not_numeric.insert(k);
    }
  }
  std::vector<std::string> out;
  for (const auto& [k, v] : values)
    if (v.size() >= 2 && !not_numeric.count(k)) out.push_back(k);
  return out;
}

std::string sweep_svg(const std::string& title, const std::vector<SweepPoint>& points,
                      const std::string& parameter) {
  // Series: the other parameters' values; points: (parameter value, metric summary).
  std::map<std::string, std::map<double, const SweepPoint*>> series;
  std::vector<std::string> metrics;
  for (const SweepPoint& p : points) {
    const nlohmann::json params = params_of(p);
    if (!params.contains(parameter) || !params[parameter].is_number()) continue;
    series[others_label(params, parameter)][params[parameter].get<double>()] = &p;
    for (const MetricSummary& m : p.metrics)
      if (std::find(metrics.begin(), metrics.end(), m.name) == metrics.end())
        metrics.push_back(m.name);
  }
  const int columns = static_cast<int>(kColumns);
  const int rows = (static_cast<int>(metrics.size()) + columns - 1) / columns;
  const double legend_h = 18.0 * static_cast<double>(series.size()) + 10;
  const double W = columns * kPanelW, H = 50 + rows * kPanelH + legend_h;
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" viewBox=\"0 0 " << W << ' ' << H
    << "\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" "
       "fill=\"white\"/>\n"
    << "<text x=\"10\" y=\"22\" font-size=\"15\">" << escape(title)
    << "</text>\n<text x=\"10\" y=\"40\" fill=\"#555\">mean over seeds, bars: 95 % CI; x: "
    << escape(parameter) << "</text>\n";
  double xlo = INFINITY, xhi = -INFINITY;
  for (const auto& [label, pts] : series)
    for (const auto& [x, p] : pts) xlo = std::min(xlo, x), xhi = std::max(xhi, x);
  if (!(xhi > xlo)) xhi = xlo + 1.0;
  for (std::size_t m = 0; m < metrics.size(); ++m) {
    const double ox = static_cast<double>(m % static_cast<std::size_t>(columns)) * kPanelW;
    const double oy = 50 + static_cast<double>(m / static_cast<std::size_t>(columns)) * kPanelH;
    const double pw = kPanelW - kMargin - 12, ph = kPanelH - 60;
    double ylo = INFINITY, yhi = -INFINITY;
    for (const auto& [label, pts] : series)
      for (const auto& [x, p] : pts)
        for (const MetricSummary& ms : p->metrics)
          if (ms.name == metrics[m] && std::isfinite(ms.mean))
            ylo = std::min(ylo, ms.mean - ms.ci95), yhi = std::max(yhi, ms.mean + ms.ci95);
    if (!std::isfinite(ylo)) continue;
    if (!(yhi > ylo)) ylo -= 0.5, yhi += 0.5;
    const auto X = [&](double x) { return ox + kMargin + (x - xlo) / (xhi - xlo) * pw; };
    const auto Y = [&](double y) { return oy + 24 + (1.0 - (y - ylo) / (yhi - ylo)) * ph; };
    s << "<g class=\"metric\" id=\"" << escape(metrics[m]) << "\">\n<text x=\"" << ox + kMargin
      << "\" y=\"" << oy + 14 << "\">" << escape(metrics[m]) << "</text>\n<rect x=\""
      << ox + kMargin << "\" y=\"" << oy + 24 << "\" width=\"" << pw << "\" height=\"" << ph
      << "\" fill=\"none\" stroke=\"#bbb\"/>\n";
    for (double v : {ylo, yhi})
      s << "<text x=\"" << ox + kMargin - 4 << "\" y=\"" << Y(v) + 4
        << "\" text-anchor=\"end\" fill=\"#555\">" << fmt(v) << "</text>\n";
    for (double v : {xlo, xhi})
      s << "<text x=\"" << X(v) << "\" y=\"" << oy + 24 + ph + 14
        << "\" text-anchor=\"middle\" fill=\"#555\">" << fmt(v) << "</text>\n";
    std::size_t c = 0;
    for (const auto& [label, pts] : series) {
      const char* colour = kColours[c++ % (sizeof kColours / sizeof *kColours)];
      std::ostringstream line;
      for (const auto& [x, p] : pts)
        for (const MetricSummary& ms : p->metrics) {
          if (ms.name != metrics[m] || !std::isfinite(ms.mean)) continue;
          line << (line.tellp() > 0 ? " " : "") << X(x) << ',' << Y(ms.mean);
          s << "<line x1=\"" << X(x) << "\" x2=\"" << X(x) << "\" y1=\"" << Y(ms.mean - ms.ci95)
            << "\" y2=\"" << Y(ms.mean + ms.ci95) << "\" stroke=\"" << colour
            << "\"/>\n<circle class=\"mean\" cx=\"" << X(x) << "\" cy=\"" << Y(ms.mean)
            << "\" r=\"3\" fill=\"" << colour << "\"><title>" << escape(parameter) << " = "
            << fmt(x) << ": " << fmt(ms.mean) << " +- " << fmt(ms.ci95) << " (n " << ms.n
            << ")</title></circle>\n";
        }
      s << "<polyline points=\"" << line.str() << "\" fill=\"none\" stroke=\"" << colour
        << "\"/>\n";
    }
    s << "</g>\n";
  }
  double ly = 50 + rows * kPanelH + 10;
  std::size_t c = 0;
  for (const auto& [label, pts] : series) {
    const char* colour = kColours[c++ % (sizeof kColours / sizeof *kColours)];
    s << "<rect x=\"10\" y=\"" << ly - 9 << "\" width=\"12\" height=\"10\" fill=\"" << colour
      << "\"/><text x=\"28\" y=\"" << ly << "\">" << escape(label) << "</text>\n";
    ly += 18;
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace robocoop::experiments
