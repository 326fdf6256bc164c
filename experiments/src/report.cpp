#include "robocoop/experiments/report.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "robocoop/experiments/summary.hpp"

namespace robocoop::experiments {

namespace {

// DESIGN.md §8's metric names, in its order: reports list them so.
constexpr std::array<const char*, 24> kMetricOrder = {
    "makespan_s",          "makespan_lower_bound_s", "goals_reached",    "robots",           "collisions_robot",
    "collisions_obstacle", "min_separation_m", "min_clearance_m",  "comm_breaks",
    "path_length_m",       "energy_j",         "tracking_rmse_m",  "formation_rmse_m",
    "localisation_rmse_m", "planner_solves",   "planner_failures", "planner_ms_p50",
    "planner_ms_p99",      "cooperations",     "deadlocks", "safety_interventions", "sim_time_s",       "wall_s",
    "realtime_factor"};

std::size_t order_of(const std::string& name) {
  for (std::size_t i = 0; i < kMetricOrder.size(); ++i)
    if (name == kMetricOrder[i]) return i;
  return kMetricOrder.size();
}

std::string text_of(sqlite3_stmt* st, int col) {
  const unsigned char* t = sqlite3_column_text(st, col);
  return t ? reinterpret_cast<const char*>(t) : "";
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string number(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

std::string short_number(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}

}  // namespace

double t_quantile_975(std::size_t df) {
  static constexpr std::array<double, 30> kTable = {
      12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469, 2.3646, 2.3060, 2.2622, 2.2281,
      2.2010,  2.1788, 2.1604, 2.1448, 2.1314, 2.1199, 2.1098, 2.1009, 2.0930, 2.0860,
      2.0796,  2.0739, 2.0687, 2.0639, 2.0595, 2.0555, 2.0518, 2.0484, 2.0452, 2.0423};
  if (df == 0) return std::nan("");
  if (df <= kTable.size()) return kTable[df - 1];
  const double z = 1.959963984540054, n = static_cast<double>(df);
  const double z3 = z * z * z, z5 = z3 * z * z;
  return z + (z3 + z) / (4.0 * n) + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * n * n);
}

MetricSummary summarise_metric(const std::string& name, std::span<const double> values) {
  MetricSummary s;
  s.name = name;
  s.n = values.size();
  if (values.empty()) return s;
  double sum = 0.0;
  for (double v : values) sum += v;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n > 1) {
    double ss = 0.0;
    for (double v : values) ss += (v - s.mean) * (v - s.mean);
    s.sd = std::sqrt(ss / static_cast<double>(s.n - 1));
    s.ci95 = t_quantile_975(s.n - 1) * s.sd / std::sqrt(static_cast<double>(s.n));
  }
  return s;
}

std::vector<SweepPoint> summarise_database(const std::string& db_path) {
  check_robocoop_database(db_path);
  ReadOnlyDatabase db(db_path);
  std::vector<SweepPoint> points;
  std::map<std::pair<std::int64_t, std::string>, std::size_t> point_of;  // (experiment, params)
  std::map<std::int64_t, std::size_t> done_runs;                         // run id -> point
  // Runs in id order: sweep points come in the order the batch planned them.
  db.each(
      "SELECT r.id, e.id, e.name, r.params, r.status FROM runs r JOIN experiments e ON "
      "e.id = r.experiment_id ORDER BY e.id, r.id",
      [&](sqlite3_stmt* st) {
        const std::int64_t run = sqlite3_column_int64(st, 0),
                           experiment = sqlite3_column_int64(st, 1);
        const std::string params = text_of(st, 3);
        auto [it, fresh] = point_of.try_emplace({experiment, params}, points.size());
        if (fresh) points.push_back({experiment, text_of(st, 2), params, 0, 0, {}});
        SweepPoint& p = points[it->second];
        if (text_of(st, 4) == "done") {
          ++p.done;
          done_runs[run] = it->second;
        } else {
          ++p.failed;
        }
      });
  std::vector<std::map<std::string, std::vector<double>>> values(points.size());
  db.each("SELECT run_id, name, value FROM metrics ORDER BY run_id, name", [&](sqlite3_stmt* st) {
    const auto it = done_runs.find(sqlite3_column_int64(st, 0));
    if (it == done_runs.end()) return;
    values[it->second][text_of(st, 1)].push_back(sqlite3_column_double(st, 2));
  });
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (const auto& [name, v] : values[i]) points[i].metrics.push_back(summarise_metric(name, v));
    std::stable_sort(points[i].metrics.begin(), points[i].metrics.end(),
                     [](const MetricSummary& a, const MetricSummary& b) {
                       return order_of(a.name) < order_of(b.name);
                     });
  }
  return points;
}

std::string report_table(const std::vector<SweepPoint>& points) {
  std::ostringstream out;
  std::int64_t experiment = -1;
  for (const SweepPoint& p : points) {
    if (p.experiment != experiment) {
      experiment = p.experiment;
      out << "experiment " << p.experiment << " (" << p.experiment_name << ")\n";
    }
    out << "  " << p.params << ": " << p.done << " runs"
        << (p.failed ? ", " + std::to_string(p.failed) + " not done" : std::string()) << "\n";
    char line[200];
    std::snprintf(line, sizeof line, "    %-22s %4s %14s %14s %14s\n", "metric", "n", "mean", "sd",
                  "95% CI +-");
    out << line;
    for (const MetricSummary& m : p.metrics) {
      std::snprintf(line, sizeof line, "    %-22s %4zu %14s %14s %14s\n", m.name.c_str(), m.n,
                    format_metric_mean(m.name, m.mean).c_str(), short_number(m.sd).c_str(),
                    short_number(m.ci95).c_str());
      out << line;
    }
  }
  return out.str();
}

std::string report_csv(const std::vector<SweepPoint>& points) {
  std::ostringstream out;
  out << "experiment,name,params,metric,n,mean,sd,ci95_low,ci95_high\n";
  for (const SweepPoint& p : points)
    for (const MetricSummary& m : p.metrics)
      out << p.experiment << ',' << csv_field(p.experiment_name) << ',' << csv_field(p.params)
          << ',' << m.name << ',' << m.n << ',' << number(m.mean) << ',' << number(m.sd) << ','
          << number(m.mean - m.ci95) << ',' << number(m.mean + m.ci95) << '\n';
  return out.str();
}

}  // namespace robocoop::experiments
