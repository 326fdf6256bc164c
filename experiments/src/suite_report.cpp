#include "robocoop/experiments/suite_report.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "robocoop/experiments/database.hpp"
#include "robocoop/experiments/generate.hpp"

namespace robocoop::experiments {

namespace {

std::string text_of(sqlite3_stmt* st, int col) {
  const unsigned char* t = sqlite3_column_text(st, col);
  return t ? reinterpret_cast<const char*>(t) : "";
}

// The nearest-rank q-quantile of v (not empty).
double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

struct RunValues {
  std::string family;
  bool done = false;
  std::map<std::string, double> metrics;
};

struct Accumulator {
  FamilyRow row;
  std::vector<double> ratios;
  void add(const RunValues& r) {
    if (!r.done) {
      ++row.not_done;
      return;
    }
    ++row.runs;
    const auto get = [&](const char* name) -> std::optional<double> {
      const auto it = r.metrics.find(name);
      if (it == r.metrics.end()) return std::nullopt;
      return it->second;
    };
    if (get("collisions_robot").value_or(0.0) > 0.0) ++row.robot_collision_runs;
    if (get("collisions_obstacle").value_or(0.0) > 0.0) ++row.obstacle_collision_runs;
    const auto makespan = get("makespan_s"), bound = get("makespan_lower_bound_s");
    if (makespan) ++row.complete_runs;
    if (makespan && bound && *bound > 0.0) ratios.push_back(*makespan / *bound);
    row.planner_solves += get("planner_solves").value_or(0.0);
    row.planner_failures += get("planner_failures").value_or(0.0);
    if (const auto p99 = get("planner_ms_p99"))
      row.planner_p99_max_ms = std::max(row.planner_p99_max_ms.value_or(0.0), *p99);
    if (const auto s = get("safety_interventions")) {
      row.safety_interventions += *s;
      ++row.filtered_runs;
    }
  }
  FamilyRow finish() {
    if (!ratios.empty()) {
      row.ratio_p50 = quantile(ratios, 0.5);
      row.ratio_p90 = quantile(ratios, 0.9);
    }
    return row;
  }
};

std::string share(std::size_t part, std::size_t whole) {
  char buf[32];
  if (whole == 0) return "-";
  std::snprintf(buf, sizeof buf, "%.1f %%",
                100.0 * static_cast<double>(part) / static_cast<double>(whole));
  return buf;
}

std::string number(double x, const char* format) {
  char buf[32];
  std::snprintf(buf, sizeof buf, format, x);
  return buf;
}

std::string fixed(const std::optional<double>& x, const char* format) {
  return x ? number(*x, format) : "-";
}

}  // namespace

std::vector<SuiteTable> summarise_suite(const std::string& db_path) {
  check_robocoop_database(db_path);
  ReadOnlyDatabase db(db_path);
  // (experiment, sweep point without the scenario) -> its runs, in run order.
  std::vector<SuiteTable> tables;
  std::map<std::pair<std::int64_t, std::string>, std::size_t> table_of;
  std::vector<std::vector<std::int64_t>> runs_of;
  std::map<std::int64_t, RunValues> runs;
  db.each(
      "SELECT r.id, e.id, e.name, r.params, r.status FROM runs r JOIN experiments e ON "
      "e.id = r.experiment_id ORDER BY e.id, r.id",
      [&](sqlite3_stmt* st) {
        nlohmann::json params = nlohmann::json::parse(text_of(st, 3), nullptr, false);
        if (!params.is_object() || !params.contains("scenario") || !params["scenario"].is_string())
          return;
        const std::string scenario = params["scenario"].get<std::string>();
        params.erase("scenario");
        const auto dash = scenario.rfind('-');
        const std::string family = dash == std::string::npos ? scenario : scenario.substr(0, dash);
        if (!is_generated_family(family)) return;
        const std::int64_t run = sqlite3_column_int64(st, 0),
                           experiment = sqlite3_column_int64(st, 1);
        const auto [it, fresh] = table_of.try_emplace({experiment, params.dump()}, tables.size());
        if (fresh) {
          tables.push_back({experiment, text_of(st, 2), params.dump(), {}});
          runs_of.emplace_back();
        }
        runs_of[it->second].push_back(run);
        runs[run] = {family, text_of(st, 4) == "done", {}};
      });
  if (tables.empty()) return tables;
  db.each("SELECT run_id, name, value FROM metrics", [&](sqlite3_stmt* st) {
    const auto it = runs.find(sqlite3_column_int64(st, 0));
    if (it != runs.end()) it->second.metrics[text_of(st, 1)] = sqlite3_column_double(st, 2);
  });
  for (std::size_t t = 0; t < tables.size(); ++t) {
    std::vector<std::string> order;
    std::map<std::string, Accumulator> by_family;
    Accumulator all;
    all.row.family = "all";
    for (std::int64_t id : runs_of[t]) {
      const RunValues& r = runs[id];
      auto [it, fresh] = by_family.try_emplace(r.family);
      if (fresh) {
        order.push_back(r.family);
        it->second.row.family = r.family;
      }
      it->second.add(r);
      all.add(r);
    }
    for (const std::string& f : order) tables[t].families.push_back(by_family[f].finish());
    tables[t].families.push_back(all.finish());
  }
  return tables;
}

std::string suite_table(const std::vector<SuiteTable>& tables) {
  std::ostringstream out;
  for (const SuiteTable& t : tables) {
    out << "experiment " << t.experiment << " (" << t.experiment_name << "), generated scenarios"
        << (t.params == "{}" ? std::string() : ", " + t.params) << "\n";
    char line[256];
    std::snprintf(line, sizeof line, "  %-10s %5s %9s %9s %9s %15s %16s %9s %12s\n", "family",
                  "runs", "robot", "obstacle", "all", "makespan / LB", "planner failed", "p99 max",
                  "safety");
    out << line;
    std::snprintf(line, sizeof line, "  %-10s %5s %9s %9s %9s %7s %7s %16s %9s %12s\n", "", "",
                  "collided", "collided", "goals", "p50", "p90", "/ solves", "ms", "per run");
    out << line;
    for (const FamilyRow& f : t.families) {
      const std::string failed =
          f.planner_solves > 0.0
              ? number(100.0 * f.planner_failures / f.planner_solves, "%.2f") + " %"
              : "-";
      const std::string interventions =
          f.filtered_runs > 0 ? number(f.safety_interventions / static_cast<double>(f.filtered_runs), "%.1f") : "-";
      std::snprintf(line, sizeof line, "  %-10s %5zu %9s %9s %9s %7s %7s %16s %9s %12s\n",
                    f.family.c_str(), f.runs, share(f.robot_collision_runs, f.runs).c_str(),
                    share(f.obstacle_collision_runs, f.runs).c_str(),
                    share(f.complete_runs, f.runs).c_str(), fixed(f.ratio_p50, "%.2f").c_str(),
                    fixed(f.ratio_p90, "%.2f").c_str(), failed.c_str(),
                    fixed(f.planner_p99_max_ms, "%.2f").c_str(), interventions.c_str());
      out << line;
      if (f.not_done > 0) out << "             (" << f.not_done << " runs not done)\n";
    }
  }
  return out.str();
}

}  // namespace robocoop::experiments
