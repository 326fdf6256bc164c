#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "robocoop/experiments/batch.hpp"
#include "robocoop/experiments/database.hpp"

namespace robocoop::experiments::cli {

namespace {

std::string clock_text(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  if (s >= 3600)
    std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else
    std::snprintf(buf, sizeof buf, "%02ld:%02ld", s / 60, s % 60);
  return buf;
}

// `--shard K/N`, else a Slurm array's task id and count, else everything.
std::optional<Shard> shard_of(const BatchArgs& args, std::string& error) {
  if (!args.shard.empty()) {
    const std::optional<Shard> s = parse_shard(args.shard);
    if (!s) error = "--shard:1:1: error: expected K/N with 0 <= K < N, got '" + args.shard + "'";
    return s;
  }
  const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
  const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
  if (id && count) {
    const std::optional<Shard> s = parse_shard(std::string(id) + "/" + count);
    if (!s)
      error = "SLURM_ARRAY_TASK_ID:1:1: error: task " + std::string(id) + " of " + count +
              " is not a shard (the array must be 0 to count - 1)";
    return s;
  }
  return Shard{};
}

}  // namespace

int batch_command(const BatchArgs& args) {
  BatchPlan plan;
  BatchOptions options;
  try {
    plan = load_batch_plan(args.plan);
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  std::string shard_error;
  const std::optional<Shard> shard = shard_of(args, shard_error);
  if (!shard) {
    std::cerr << shard_error << "\n";
    return 2;
  }
  options.shard = *shard;
  options.resume = args.resume;
  options.jobs = args.jobs > 0
                     ? args.jobs
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // A live progress line on a terminal; nothing when the output is a file or a pipe.
  const bool live = !args.quiet && isatty(fileno(stderr));
  if (live)
    options.progress = [&](const BatchProgress& p) {
      const double eta = p.done > 0 ? p.elapsed_s / static_cast<double>(p.done) *
                                          static_cast<double>(p.total - p.done)
                                    : 0.0;
      std::fprintf(stderr, "\r%s: %zu/%zu done, %zu failed, %s elapsed, ETA %s  ",
                   plan.name.c_str(), p.done, p.total, p.failed, clock_text(p.elapsed_s).c_str(),
                   p.done > 0 ? clock_text(eta).c_str() : "--:--");
      std::fflush(stderr);
    };
  BatchOutcome out;
  try {
    out = run_batch(plan, args.db, options);
  } catch (const DatabaseError& e) {
    if (live) std::fputc('\n', stderr);
    std::cerr << args.db << ":1:1: error: " << e.what() << "\n";
    return 2;
  } catch (const BatchWriteError& e) {
    // Not the input: the database failed while the batch ran. What was committed stays, and
    // --resume continues from it.
    if (live) std::fputc('\n', stderr);
    std::cerr << "robocoop: error: " << e.what() << " (the batch stopped; --resume continues it)\n";
    return 1;
  }
  if (live) std::fputc('\n', stderr);
  if (!args.quiet)
    std::cout << plan.name << ": " << out.selected << " runs"
              << (shard->count > 1 ? " in shard " + std::to_string(shard->index) + "/" +
                                         std::to_string(shard->count)
                                   : std::string())
              << ", " << out.done << " done, " << out.failed << " failed"
              << (out.skipped ? ", " + std::to_string(out.skipped) + " already done"
                              : std::string())
              << "; experiment " << out.experiment << " in " << args.db << "\n";
  return out.failed > 0 ? 1 : 0;
}

}  // namespace robocoop::experiments::cli
