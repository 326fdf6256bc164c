#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "robocoop/experiments/background_sink.hpp"
#include "robocoop/experiments/database.hpp"
#include "robocoop/experiments/replay_html.hpp"
#include "robocoop/experiments/runner.hpp"
#include "robocoop/experiments/scenario.hpp"
#include "robocoop/experiments/summary.hpp"
#include "robocoop/experiments/trajectory_plot.hpp"

namespace robocoop::experiments::cli {

namespace fs = std::filesystem;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Output paths are checked before anything runs, so bad input writes nothing.
void check_output(const std::string& path, const char* what) {
  if (path.empty()) return;
  const fs::path p(path);
  if (fs::is_directory(p))
    throw InputError({path, 1, 1}, std::string(what) + " path is a directory");
}

void make_parent(const std::string& path) {
  if (path.empty()) return;
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) fs::create_directories(parent);
}

// Keeps a run's events and decisions (for --html) and passes every row on.
class Keeping final : public RunSink {
 public:
  explicit Keeping(RunSink* next) : next_(next) {}
  void poses(std::span<const PoseRow> r) override {
    if (next_) next_->poses(r);
  }
  void events(std::span<const EventRow> r) override {
    events_.insert(events_.end(), r.begin(), r.end());
    if (next_) next_->events(r);
  }
  void decisions(std::span<const DecisionRow> r) override {
    decisions_.insert(decisions_.end(), r.begin(), r.end());
    if (next_) next_->decisions(r);
  }
  std::vector<EventRow> events_;
  std::vector<DecisionRow> decisions_;

 private:
  RunSink* next_;
};

}  // namespace

int run_command(const RunArgs& args) {
  Scenario sc;
  try {
    sc = load_command_scenario(args.scenario, args.sets, args.seed);
    check_output(args.db, "--db");
    check_output(args.svg, "--svg");
    check_output(args.html, "--html");
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }

  std::unique_ptr<Database> db;
  std::int64_t run_id = 0;
  std::vector<std::string> ids;
  for (const AgentSpec& a : sc.agents) ids.push_back(a.id);
  try {
    if (!args.db.empty()) {
      if (fs::exists(args.db)) {
        db = std::make_unique<Database>(args.db);  // refuses a file that is not ours
      } else {
        make_parent(args.db);
        db = std::make_unique<Database>(args.db);
      }
      const std::int64_t experiment = db->add_experiment(sc.name, "run", read_text(args.scenario));
      run_id = db->add_run(experiment, args.scenario, sc.seed, sc.params_json);
      std::vector<AgentRow> rows;
      for (const AgentSpec& a : sc.agents)
        rows.push_back({a.id, sc.families[a.family].name, sc.families[a.family].model});
      db->add_agents(run_id, rows);
    }
  } catch (const DatabaseError& e) {
    std::cerr << args.db << ":1:1: error: " << e.what() << "\n";
    return 2;
  }

  RunResult result;
  std::optional<Keeping> keeping;
  try {
    // The rows go to SQLite on a thread of their own, while the run goes on.
    std::optional<DatabaseSink> sink;
    std::optional<BackgroundSink> background;
    if (db) {
      sink.emplace(*db, run_id, ids);
      background.emplace(*sink);
    }
    RunOptions options;
    options.threads = args.threads;
    options.sink = background ? &*background : nullptr;
    if (!args.html.empty()) {
      keeping.emplace(options.sink);
      options.sink = &*keeping;
    }
    options.keep_poses = !args.svg.empty() || !args.html.empty();
    result = run_scenario(sc, options);
    if (background) background->drain();
    if (db) db->finish_run(run_id, result.metrics, "done", result.wall_s, "");
  } catch (const std::exception& e) {
    std::cerr << "robocoop: error: the run failed: " << e.what() << "\n";
    if (db) {
      try {
        db->finish_run(run_id, {}, "failed", result.wall_s, e.what());
      } catch (const std::exception&) {
      }
    }
    return 1;
  }

  if (!args.svg.empty()) {
    make_parent(args.svg);
    std::ofstream out(args.svg, std::ios::binary);
    out << trajectory_svg(sc.name + " (seed " + std::to_string(sc.seed) + ")", sc.world,
                          plot_agents(sc), result.poses);
    if (!out) {
      std::cerr << "robocoop: error: cannot write " << args.svg << "\n";
      return 1;
    }
  }
  if (!args.html.empty()) {
    make_parent(args.html);
    std::ofstream out(args.html, std::ios::binary);
    out << replay_html(sc.name + " (seed " + std::to_string(sc.seed) + ")", sc, result.poses,
                       keeping->events_, keeping->decisions_);
    if (!out) {
      std::cerr << "robocoop: error: cannot write " << args.html << "\n";
      return 1;
    }
  }
  if (!args.quiet) {
    std::cout << sc.name << " (seed " << sc.seed << "): " << sc.agents.size() << " robots, "
              << format_metric_value("sim_time_s", result.sim_time_s) << " s simulated in "
              << format_metric_value("wall_s", result.wall_s) << " s\n";
    std::cout << summary_table(result.metrics);
    if (db) std::cout << "results: " << args.db << " (run " << run_id << ")\n";
    if (!args.svg.empty()) std::cout << "plot: " << args.svg << "\n";
    if (!args.html.empty()) std::cout << "replay: " << args.html << "\n";
  }
  return 0;
}

}  // namespace robocoop::experiments::cli
