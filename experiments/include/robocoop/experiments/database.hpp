#pragma once
// The results database: SQLite, schema version 1 of DESIGN.md §8, WAL mode. Each run is
// written in its own transactions; its row says `done` only once all its rows are committed.
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "robocoop/experiments/records.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace robocoop::experiments {

class DatabaseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct AgentRow {
  std::string agent;
  std::string family;
  std::string model;
};

// A run a batch plans: its row is created `pending` once, and found again on resume.
struct PlannedRun {
  std::string scenario;
  std::uint64_t seed = 0;
  std::string params_json;
};
struct RunState {
  std::int64_t id = 0;
  std::string status;
};

// Everything one run recorded, written at once (batches).
struct RecordedRun {
  std::int64_t run = 0;
  std::vector<std::string> agent_ids;
  std::vector<AgentRow> agents;
  std::vector<PoseRow> poses;
  std::vector<EventRow> events;
  std::vector<DecisionRow> decisions;
  std::vector<MetricRow> metrics;
  std::string status;  // done | failed
  std::string error;
  std::string started_at;
  double wall_s = 0.0;
};

class Database {
 public:
  static constexpr int kSchemaVersion = 1;

  // Opens (creating it and its schema if needed) the database at `path`. Throws DatabaseError
  // if the file is not a robocoop database of this schema version.
  explicit Database(const std::string& path);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  std::int64_t add_experiment(const std::string& name, const std::string& kind,
                              const std::string& plan);
  // A new run row, status `running`.
  std::int64_t add_run(std::int64_t experiment, const std::string& scenario, std::uint64_t seed,
                       const std::string& params_json);
  void add_agents(std::int64_t run, std::span<const AgentRow> rows);
  void add_poses(std::int64_t run, std::span<const PoseRow> rows,
                 std::span<const std::string> agent_ids);
  void add_events(std::int64_t run, std::span<const EventRow> rows,
                  std::span<const std::string> agent_ids);
  void add_decisions(std::int64_t run, std::span<const DecisionRow> rows,
                     std::span<const std::string> agent_ids);
  // Writes the metrics and marks the run `done` (or `failed` with `error`), in one transaction.
  void finish_run(std::int64_t run, std::span<const MetricRow> metrics, const std::string& status,
                  double wall_s, const std::string& error);

  // The latest experiment of that name, kind and plan text.
  std::optional<std::int64_t> find_experiment(const std::string& name, const std::string& kind,
                                              const std::string& plan);
  // The rows of `runs` (created `pending` where absent, UNIQUE(experiment_id, params, seed)),
  // in their order, with their status; in one transaction.
  std::vector<RunState> ensure_runs(std::int64_t experiment, std::span<const PlannedRun> runs);
  // A run's rows, metrics and status in one transaction (replacing any earlier attempt's).
  void write_run(const RecordedRun& run);

  // Copies another robocoop database's experiments and runs into this one (`merge`): a batch
  // experiment is the same one here when its name and plan are (each shard of a batch made its
  // own); any other when everything about it is. A run already here is kept unless it is not
  // done and the other's is. So merging twice, or in any order, gives the same rows. Throws
  // DatabaseError if `other` is not a robocoop database of this schema version.
  struct MergeCount {
    std::size_t added = 0;     // runs copied in
    std::size_t replaced = 0;  // runs here not done, replaced by a done one
    std::size_t kept = 0;      // runs already here
  };
  MergeCount merge_from(const std::string& other);

  void exec(const std::string& sql);
  sqlite3* handle() { return db_; }

 private:
  sqlite3* db_ = nullptr;
};

// Streams a run's rows into the database, each batch in its own transaction.
class DatabaseSink final : public RunSink {
 public:
  DatabaseSink(Database& db, std::int64_t run, std::vector<std::string> agent_ids)
      : db_(db), run_(run), ids_(std::move(agent_ids)) {}
  void poses(std::span<const PoseRow> rows) override { db_.add_poses(run_, rows, ids_); }
  void events(std::span<const EventRow> rows) override { db_.add_events(run_, rows, ids_); }
  void decisions(std::span<const DecisionRow> rows) override {
    db_.add_decisions(run_, rows, ids_);
  }

 private:
  Database& db_;
  std::int64_t run_;
  std::vector<std::string> ids_;
};

// A read-only connection to a database (checks, reports): nothing in the file changes.
class ReadOnlyDatabase {
 public:
  explicit ReadOnlyDatabase(const std::string& path);  // throws DatabaseError
  ~ReadOnlyDatabase();
  ReadOnlyDatabase(const ReadOnlyDatabase&) = delete;
  ReadOnlyDatabase& operator=(const ReadOnlyDatabase&) = delete;
  // Calls row(statement) for every row of `sql`, its first parameter bound to `param` if given.
  void each(const char* sql, const std::function<void(sqlite3_stmt*)>& row,
            std::optional<std::int64_t> param = std::nullopt);

 private:
  sqlite3* db_ = nullptr;
};

// Throws DatabaseError unless `path` is a robocoop database of this schema version; reads only.
void check_robocoop_database(const std::string& path);

std::string utc_now_iso8601();
std::string host_name();

}  // namespace robocoop::experiments
