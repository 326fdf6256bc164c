#pragma once
// Batch experiments (DESIGN.md §7): a plan file names a scenario, seeds and a cartesian sweep
// over paths into the scenario; every combination is one run. Runs go to one database, several
// at a time, with a single writer; a run's rows commit with its `done`, so a batch killed at any
// moment resumes without losing or repeating a finished run (`UNIQUE(experiment_id, params,
// seed)`). docs/batch.md.
#include <cstdint>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "robocoop/experiments/generate.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace robocoop::experiments {

// One run of a plan: its sweep point and seed. Its scenario was loaded and validated when the
// plan was, and is loaded again where it runs (keeping them all would cost tens of KB a run).
struct BatchRun {
  // In the plan's order: generated scenarios (for a `generate:` plan), then sweep points (first
  // key slowest), then seeds.
  std::size_t index = 0;
  std::uint64_t seed = 0;
  // The sweep point, as runs.params; a generated run's also names its scenario
  // ({"scenario": "cross-17", ...}), so that the runs of one seed stay apart.
  std::string params_json;
  LoadOptions options;  // the sweep point and the plan's record settings as --set, the seed
  // The generated scenario it runs (a `generate:` plan), else the plan's `scenario`.
  std::optional<GeneratedReference> generated;
};

struct BatchPlan {
  std::string file;
  std::string text;  // the plan as written (experiments.plan)
  std::string name;
  std::string scenario_file;  // resolved against the plan's folder; empty for a `generate:` plan
  bool record_poses = true;
  double timeout_s = 0.0;  // wall seconds per run; 0: none
  std::vector<BatchRun> runs;
};

// Reads and validates a plan and every run it makes, before anything runs. Throws InputError
// with every problem located in the plan (a sweep value that the scenario refuses is reported
// where the plan gives it) or in the scenario.
BatchPlan load_batch_plan(const std::string& file);

// The run's scenario, as the plan's loading validated it.
Scenario load_batch_run(const BatchPlan& plan, const BatchRun& run);

// Where a generated run's scenario file is written for a batch into `db_path`: the folder
// `scenarios/` beside the database, as <family>-<seed>.yaml (runs.scenario names it, so that
// `report --run`, replays and `robocoop run` read the very file).
std::string generated_scenario_path(const std::string& db_path, const GeneratedReference& g);

// Every N-th run, from the K-th (0 <= K < N): `--shard K/N`, or a Slurm array's
// SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_COUNT.
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
  bool selects(std::size_t run) const { return run % count == index; }
};
// "K/N"; nullopt when it is not that with 0 <= K < N.
std::optional<Shard> parse_shard(const std::string& text);

struct BatchProgress {
  std::size_t total = 0;  // runs this invocation is to do
  std::size_t done = 0;
  std::size_t failed = 0;
  double elapsed_s = 0.0;
};

struct BatchOptions {
  int jobs = 1;  // runs at a time
  Shard shard;
  bool resume = false;  // continue the latest batch of this plan in the database
  // Called by the writer after each run is recorded (and once at the start).
  std::function<void(const BatchProgress&)> progress;
};

struct BatchOutcome {
  std::int64_t experiment = 0;
  std::size_t selected = 0;  // runs of the plan in this shard
  std::size_t skipped = 0;   // of those, already done (resume)
  std::size_t done = 0;
  std::size_t failed = 0;
};

// A run's rows could not be written: the batch stopped (what was committed stays).
class BatchWriteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs the plan's selected runs into the database at `db_path` (created if absent). Throws
// DatabaseError when the database cannot be opened or used before any run starts (bad input),
// BatchWriteError when it fails while runs are written (the workers then stop).
BatchOutcome run_batch(const BatchPlan& plan, const std::string& db_path,
                       const BatchOptions& options);

}  // namespace robocoop::experiments
