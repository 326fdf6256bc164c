#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "robocoop/experiments/batch.hpp"
#include "robocoop/experiments/database.hpp"
#include "robocoop/experiments/runner.hpp"

namespace robocoop::experiments {

namespace {

using Clock = std::chrono::steady_clock;

// A run's rows, kept in memory until the writer commits them with its `done`.
class Collector final : public RunSink {
 public:
  explicit Collector(RecordedRun& out, bool keep_poses) : out_(out), keep_poses_(keep_poses) {}
  void poses(std::span<const PoseRow> rows) override {
    if (keep_poses_) out_.poses.insert(out_.poses.end(), rows.begin(), rows.end());
  }
  void events(std::span<const EventRow> rows) override {
    out_.events.insert(out_.events.end(), rows.begin(), rows.end());
  }
  void decisions(std::span<const DecisionRow> rows) override {
    out_.decisions.insert(out_.decisions.end(), rows.begin(), rows.end());
  }

 private:
  RecordedRun& out_;
  bool keep_poses_;
};

// Physics steps between two looks at the wall clock.
constexpr int kTimeoutCheck = 256;

RecordedRun execute(const BatchRun& run, std::int64_t id, const BatchPlan& plan) {
  RecordedRun out;
  out.run = id;
  out.started_at = utc_now_iso8601();
  const Clock::time_point start = Clock::now();
  try {
    const Scenario sc = load_batch_run(plan, run);
    for (const AgentSpec& a : sc.agents) {
      out.agent_ids.push_back(a.id);
      out.agents.push_back({a.id, sc.families[a.family].name, sc.families[a.family].model});
    }
    Collector collector(out, plan.record_poses);
    RunOptions options;
    options.sink = &collector;
    Simulation sim(sc, options);
    for (int k = 0; sim.step(); ++k) {
      if (plan.timeout_s > 0.0 && k % kTimeoutCheck == 0 &&
          std::chrono::duration<double>(Clock::now() - start).count() > plan.timeout_s)
        throw std::runtime_error("timeout: the run took longer than " +
                                 std::to_string(plan.timeout_s) + " s (wall)");
    }
    const RunResult result = sim.finish();
    out.metrics = result.metrics;
    out.status = "done";
    out.wall_s = result.wall_s;
  } catch (const std::exception& e) {
    // A failed run keeps only its failure: its partial rows would be mistaken for results.
    out.agents.clear();
    out.poses.clear();
    out.events.clear();
    out.decisions.clear();
    out.metrics.clear();
    out.status = "failed";
    out.error = e.what();
    out.wall_s = std::chrono::duration<double>(Clock::now() - start).count();
  }
  return out;
}

// A generated run's scenario, as a file a user can open and run again (runs.scenario names it).
void write_generated(const std::string& path, const GeneratedReference& g) {
  const std::string text = generate_scenario(g.family, g.seed).yaml;
  {
    std::ifstream in(path, std::ios::binary);
    std::stringstream was;
    was << in.rdbuf();
    if (in && was.str() == text) return;
  }
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw DatabaseError("cannot write the generated scenario " + path);
}

}  // namespace

BatchOutcome run_batch(const BatchPlan& plan, const std::string& db_path,
                       const BatchOptions& options) {
  const std::filesystem::path parent = std::filesystem::path(db_path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  Database db(db_path);
  BatchOutcome outcome;
  std::optional<std::int64_t> experiment;
  if (options.resume) experiment = db.find_experiment(plan.name, "batch", plan.text);
  if (!experiment) experiment = db.add_experiment(plan.name, "batch", plan.text);
  outcome.experiment = *experiment;

  std::vector<const BatchRun*> selected;
  std::vector<PlannedRun> planned;
  std::set<std::string> written;  // generated scenario files, each written once
  for (const BatchRun& r : plan.runs) {
    if (!options.shard.selects(r.index)) continue;
    selected.push_back(&r);
    std::string scenario = plan.scenario_file;
    if (r.generated) {
      scenario = generated_scenario_path(db_path, *r.generated);
      if (written.insert(scenario).second) write_generated(scenario, *r.generated);
    }
    planned.push_back({scenario, r.seed, r.params_json});
  }
  outcome.selected = selected.size();
  const std::vector<RunState> states = db.ensure_runs(*experiment, planned);
  std::vector<std::pair<const BatchRun*, std::int64_t>> to_run;
  for (std::size_t i = 0; i < selected.size(); ++i) {
    if (states[i].status == "done")
      ++outcome.skipped;
    else
      to_run.emplace_back(selected[i], states[i].id);
  }

  // Workers run; this thread alone writes, each run in one transaction.
  std::mutex mutex;
  std::condition_variable ready;
  std::deque<RecordedRun> finished;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};  // the writer failed: no more runs
  const auto work = [&] {
    for (std::size_t i = next++; i < to_run.size() && !stop; i = next++) {
      RecordedRun r = execute(*to_run[i].first, to_run[i].second, plan);
      {
        std::lock_guard lock(mutex);
        finished.push_back(std::move(r));
      }
      ready.notify_one();
    }
  };
  const Clock::time_point start = Clock::now();
  BatchProgress progress{to_run.size(), 0, 0, 0.0};
  if (options.progress) options.progress(progress);
  const std::size_t jobs =
      std::clamp<std::size_t>(static_cast<std::size_t>(std::max(1, options.jobs)), 1,
                              std::max<std::size_t>(1, to_run.size()));
  std::vector<std::jthread> workers;
  for (std::size_t j = 0; j < jobs; ++j) workers.emplace_back(work);
  for (std::size_t written = 0; written < to_run.size(); ++written) {
    RecordedRun r;
    {
      std::unique_lock lock(mutex);
      ready.wait(lock, [&] { return !finished.empty(); });
      r = std::move(finished.front());
      finished.pop_front();
    }
    try {
      db.write_run(r);
    } catch (const std::exception& e) {
      stop = true;
      throw BatchWriteError(std::string("cannot record run ") + std::to_string(r.run) + ": " +
                            e.what());
    }
    if (r.status == "done")
      ++outcome.done;
    else
      ++outcome.failed;
    progress.done = outcome.done + outcome.failed;
    progress.failed = outcome.failed;
    progress.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
    if (options.progress) options.progress(progress);
  }
  return outcome;
}

}  // namespace robocoop::experiments
