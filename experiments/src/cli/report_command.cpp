#include <sqlite3.h>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "robocoop/experiments/database.hpp"
#include "robocoop/experiments/replay_html.hpp"
#include "robocoop/experiments/report.hpp"
#include "robocoop/experiments/scenario.hpp"
#include "robocoop/experiments/suite_report.hpp"
#include "robocoop/experiments/summary.hpp"
#include "robocoop/experiments/sweep_plot.hpp"
#include "robocoop/experiments/trajectory_plot.hpp"

namespace robocoop::experiments::cli {

namespace fs = std::filesystem;

namespace {

std::string column(sqlite3_stmt* st, int c) {
  const unsigned char* t = sqlite3_column_text(st, c);
  return t ? reinterpret_cast<const char*>(t) : "";
}

std::optional<double> optional_column(sqlite3_stmt* st, int c) {
  if (sqlite3_column_type(st, c) == SQLITE_NULL) return std::nullopt;
  return sqlite3_column_double(st, c);
}

struct StoredRun {
  std::string scenario, params, status;
  std::uint64_t seed = 0;
  std::vector<MetricRow> metrics;
  std::vector<std::pair<std::string, PoseRow>> poses;  // agent id, row (agent index unset)
  std::vector<std::pair<std::string, EventRow>> events;
  std::vector<std::pair<std::string, DecisionRow>> decisions;
};

std::optional<StoredRun> read_run(const std::string& db, std::int64_t id) {
  ReadOnlyDatabase h(db);
  StoredRun run;
  bool found = false;
  const auto each = [&](const char* sql, const std::function<void(sqlite3_stmt*)>& row) {
    h.each(sql, row, id);
  };
  {
    each("SELECT scenario, params, status, seed FROM runs WHERE id=?", [&](sqlite3_stmt* st) {
      found = true;
      run.scenario = column(st, 0);
      run.params = column(st, 1);
      run.status = column(st, 2);
      run.seed = static_cast<std::uint64_t>(sqlite3_column_int64(st, 3));
    });
    each("SELECT name, value FROM metrics WHERE run_id=? ORDER BY rowid", [&](sqlite3_stmt* st) {
      run.metrics.push_back({column(st, 0), sqlite3_column_double(st, 1)});
    });
    each(
        "SELECT agent, t, x, y, theta, v, w, x_est, y_est, theta_est, x_ref, y_ref FROM poses "
        "WHERE run_id=? ORDER BY rowid",
        [&](sqlite3_stmt* st) {
          PoseRow p;
          p.t = sqlite3_column_double(st, 1);
          p.x = sqlite3_column_double(st, 2);
          p.y = sqlite3_column_double(st, 3);
          p.theta = sqlite3_column_double(st, 4);
          p.v = sqlite3_column_double(st, 5);
          p.w = sqlite3_column_double(st, 6);
          p.x_est = optional_column(st, 7);
          p.y_est = optional_column(st, 8);
          p.theta_est = optional_column(st, 9);
          p.x_ref = optional_column(st, 10);
          p.y_ref = optional_column(st, 11);
          run.poses.emplace_back(column(st, 0), p);
        });
    each("SELECT agent, t, kind, detail FROM events WHERE run_id=? ORDER BY rowid",
         [&](sqlite3_stmt* st) {
           run.events.emplace_back(column(st, 0), EventRow{sqlite3_column_double(st, 1), 0,
                                                           column(st, 2), column(st, 3)});
         });
    each(
        "SELECT source, t, interaction, target, priority, policy FROM decisions WHERE run_id=? "
        "ORDER BY rowid",
        [&](sqlite3_stmt* st) {
          DecisionRow d;
          d.t = sqlite3_column_double(st, 1);
          d.interaction = column(st, 2);
          d.targets = column(st, 3);
          d.priority = sqlite3_column_double(st, 4);
          d.policy = column(st, 5);
          run.decisions.emplace_back(column(st, 0), d);
        });
  }
  if (!found) return std::nullopt;
  return run;
}

// The run's scenario as it ran: its file with the run's sweep point and seed.
Scenario scenario_of(const StoredRun& run) {
  LoadOptions options;
  options.seed = run.seed;
  // runs.params is {path: value}: each a --set, JSON being YAML.
  const nlohmann::json params =
      nlohmann::json::parse(run.params.empty() ? "{}" : run.params, nullptr, false);
  if (params.is_object())
    for (const auto& [key, value] : params.items())
      if (key != "scenario")  // a generated run's scenario, which runs.scenario names
        options.overrides.push_back(key + "=" + value.dump());
  return load_scenario(run.scenario, options);
}

// Writes `text` to `path`; throws when it could not.
void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace

int report_command(const ReportArgs& args) {
  try {
    check_robocoop_database(args.db);
  } catch (const DatabaseError& e) {
    std::cerr << args.db << ":1:1: error: " << e.what() << "\n";
    return 2;
  }
  if (!args.html.empty() && !args.run) {
    std::cerr << "--html:1:1: error: --html replays one run: give --run ID\n";
    return 2;
  }
  for (const std::string* out : {&args.csv, &args.svg})
    if (!out->empty() && fs::exists(*out) && fs::is_directory(*out) != (out == &args.svg)) {
      std::cerr << *out
                << ":1:1: error: " << (out == &args.svg ? "--svg is a folder" : "--csv is a file")
                << "\n";
      return 2;
    }
  try {
    if (args.run) {
      const std::optional<StoredRun> run = read_run(args.db, *args.run);
      if (!run) {
        std::cerr << "--run:1:1: error: no run " << *args.run << " in " << args.db << "\n";
        return 2;
      }
      std::cout << "run " << *args.run << ": " << run->scenario << ", seed " << run->seed << ", "
                << run->params << ", " << run->status << "\n"
                << summary_table(run->metrics);
      if (!args.svg.empty() || !args.html.empty()) {
        Scenario sc;
        try {
          sc = scenario_of(*run);
        } catch (const InputError& e) {
          std::cerr << e.what() << "\n(the run's scenario must still be where it ran from)\n";
          return 2;
        }
        std::map<std::string, std::uint32_t> index;
        for (std::size_t i = 0; i < sc.agents.size(); ++i)
          index[sc.agents[i].id] = static_cast<std::uint32_t>(i);
        // The stored rows with their agents' indices in the scenario (rows of unknown agents
        // are dropped).
        const auto indexed = [&](const auto& stored) {
          std::vector<std::decay_t<decltype(stored.front().second)>> out;
          for (auto [agent, row] : stored) {
            const auto it = index.find(agent);
            if (it == index.end()) continue;
            row.agent = it->second;
            out.push_back(row);
          }
          return out;
        };
        const std::vector<PoseRow> poses = indexed(run->poses);
        const std::string title = sc.name + " (run " + std::to_string(*args.run) + ", seed " +
                                  std::to_string(run->seed) + ")";
        if (!args.svg.empty()) {
          fs::create_directories(args.svg);
          const fs::path file = fs::path(args.svg) / ("run-" + std::to_string(*args.run) + ".svg");
          std::ofstream(file, std::ios::binary)
              << trajectory_svg(title, sc.world, plot_agents(sc), poses);
          std::cout << "plot: " << file.string() << "\n";
        }
        if (!args.html.empty()) {
          const fs::path parent = fs::path(args.html).parent_path();
          if (!parent.empty()) fs::create_directories(parent);
          write_file(args.html,
                     replay_html(title, sc, poses, indexed(run->events), indexed(run->decisions)));
          std::cout << "replay: " << args.html << "\n";
        }
      }
      return 0;
    }
    const std::vector<SweepPoint> points = summarise_database(args.db);
    // The runs of generated scenarios are summarised per family (suite_table), not one
    // scenario at a time.
    std::vector<SweepPoint> plain;
    for (const SweepPoint& p : points) {
      const nlohmann::json params = nlohmann::json::parse(p.params, nullptr, false);
      if (!(params.is_object() && params.contains("scenario"))) plain.push_back(p);
    }
    std::cout << report_table(plain) << suite_table(summarise_suite(args.db));
    if (!args.svg.empty()) {
      // One file per experiment and numeric swept parameter.
      std::map<std::int64_t, std::vector<SweepPoint>> by_experiment;
      for (const SweepPoint& p : points) by_experiment[p.experiment].push_back(p);
      fs::create_directories(args.svg);
      for (const auto& [experiment, pts] : by_experiment)
        for (const std::string& parameter : swept_numeric_parameters(pts)) {
          const fs::path file = fs::path(args.svg) / ("experiment-" + std::to_string(experiment) +
                                                      "-" + parameter + ".svg");
          write_file(file.string(), sweep_svg(pts.front().experiment_name + " (experiment " +
                                                  std::to_string(experiment) + ")",
                                              pts, parameter));
          std::cout << "plot: " << file.string() << "\n";
        }
    }
    if (!args.csv.empty()) {
      const fs::path parent = fs::path(args.csv).parent_path();
      if (!parent.empty()) fs::create_directories(parent);
      write_file(args.csv, report_csv(points));
      std::cout << "csv: " << args.csv << "\n";
    }
  } catch (const DatabaseError& e) {
    std::cerr << args.db << ":1:1: error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}

}  // namespace robocoop::experiments::cli
