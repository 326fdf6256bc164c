// What recording costs (issue 7's figure): the triangle demo run without a sink, into memory,
// and into SQLite with poses every 0.1 s (as `robocoop run --db` does). The target: recording
// adds at most 10 % to a run's wall time.
#include <benchmark/benchmark.h>

#include <unistd.h>
#include <filesystem>
#include <optional>
#include <string>

#include "robocoop/experiments/background_sink.hpp"
#include "robocoop/experiments/database.hpp"
#include "robocoop/experiments/runner.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace {

using namespace robocoop::experiments;

const Scenario& triangle() {
  static const Scenario sc =
      load_scenario(ROBOCOOP_SOURCE_DIR "/experiments/scenarios/triangle.yaml");
  return sc;
}

class Discard final : public RunSink {
 public:
  void poses(std::span<const PoseRow> r) override { n_ += r.size(); }
  void events(std::span<const EventRow> r) override { n_ += r.size(); }
  void decisions(std::span<const DecisionRow> r) override { n_ += r.size(); }
  std::size_t n_ = 0;
};

void BM_TriangleNoRecording(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(run_scenario(triangle()).metrics.size());
}

void BM_TriangleRowsDiscarded(benchmark::State& state) {
  for (auto _ : state) {
    Discard d;
    RunOptions o;
    o.sink = &d;
    benchmark::DoNotOptimize(run_scenario(triangle(), o).metrics.size());
    state.counters["rows"] = static_cast<double>(d.n_);
  }
}

// Into SQLite with poses every 0.1 s: from the run's own thread, or (as `robocoop run --db`
// records) from a thread of its own.
void into_sqlite(benchmark::State& state, bool background) {
  const std::string path = std::filesystem::temp_directory_path() /
                           ("robocoop-bench-recording-" + std::to_string(::getpid()) + ".sqlite");
  std::filesystem::remove(path);
  {
    Database db(path);
    const std::int64_t experiment = db.add_experiment("bench", "run", "");
    std::vector<std::string> ids;
    for (const AgentSpec& a : triangle().agents) ids.push_back(a.id);
    std::uint64_t k = 0;
    for (auto _ : state) {
      const std::int64_t run = db.add_run(experiment, "triangle.yaml", k++, "{}");
      DatabaseSink sink(db, run, ids);
      std::optional<BackgroundSink> writer;
      if (background) writer.emplace(sink);
      RunOptions o;
      o.sink = writer ? static_cast<RunSink*>(&*writer) : &sink;
      const RunResult r = run_scenario(triangle(), o);
      if (writer) writer->drain();
      db.finish_run(run, r.metrics, "done", r.wall_s, "");
    }
  }
  for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path + suffix);
}

void BM_TriangleIntoSqlite(benchmark::State& state) {
  into_sqlite(state, false);
}
void BM_TriangleIntoSqliteInBackground(benchmark::State& state) {
  into_sqlite(state, true);
}

BENCHMARK(BM_TriangleNoRecording)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TriangleRowsDiscarded)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TriangleIntoSqlite)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_TriangleIntoSqliteInBackground)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
