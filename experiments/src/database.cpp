#include "robocoop/experiments/database.hpp"

#include <sqlite3.h>
#include <unistd.h>

#include <chrono>
#include <ctime>

namespace robocoop::experiments {

namespace {

const char* kSchema = R"sql(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT);
CREATE TABLE IF NOT EXISTS experiments(id INTEGER PRIMARY KEY, name TEXT, kind TEXT, plan TEXT,
  created_at TEXT, host TEXT, robocoop_version TEXT);
CREATE TABLE IF NOT EXISTS runs(id INTEGER PRIMARY KEY, experiment_id INTEGER, scenario TEXT,
  seed INTEGER, params TEXT, status TEXT, started_at TEXT, finished_at TEXT, wall_s REAL, error TEXT,
  UNIQUE(experiment_id, params, seed));
CREATE TABLE IF NOT EXISTS agents(run_id INTEGER, agent TEXT, family TEXT, model TEXT,
  PRIMARY KEY(run_id, agent));
CREATE TABLE IF NOT EXISTS metrics(run_id INTEGER, name TEXT, value REAL, PRIMARY KEY(run_id, name));
CREATE TABLE IF NOT EXISTS poses(run_id INTEGER, t REAL, agent TEXT, x REAL, y REAL, theta REAL,
  v REAL, w REAL, x_est REAL, y_est REAL, theta_est REAL, x_ref REAL, y_ref REAL);
CREATE TABLE IF NOT EXISTS decisions(run_id INTEGER, t REAL, source TEXT, interaction TEXT,
  target TEXT, priority REAL, policy TEXT);
CREATE TABLE IF NOT EXISTS events(run_id INTEGER, t REAL, agent TEXT, kind TEXT, detail TEXT);
)sql";

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &stmt_, nullptr) != SQLITE_OK)
      throw DatabaseError(std::string("SQLite: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& s) {
    sqlite3_bind_text(stmt_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Statement& bind(int i, double x) {
    sqlite3_bind_double(stmt_, i, x);
    return *this;
  }
  Statement& bind(int i, std::int64_t x) {
    sqlite3_bind_int64(stmt_, i, x);
    return *this;
  }
  Statement& bind_text_or_null(int i, const std::string& s) {
    if (!s.empty()) return bind(i, s);
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  Statement& bind(int i, const std::optional<double>& x) {
    if (x) return bind(i, *x);
    sqlite3_bind_null(stmt_, i);
    return *this;
  }
  void step() {
    const int rc = sqlite3_step(stmt_);
    if (rc != SQLITE_DONE && rc != SQLITE_ROW)
      throw DatabaseError(std::string("SQLite: ") + sqlite3_errmsg(db_));
    sqlite3_reset(stmt_);
  }
  bool row() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc != SQLITE_DONE) throw DatabaseError(std::string("SQLite: ") + sqlite3_errmsg(db_));
    return false;
  }
  std::string text(int col) {
    const unsigned char* s = sqlite3_column_text(stmt_, col);
    return s ? reinterpret_cast<const char*>(s) : "";
  }
  std::int64_t int64(int col) { return sqlite3_column_int64(stmt_, col); }
  void reset() { sqlite3_reset(stmt_); }

 private:
  sqlite3* db_;
  sqlite3_stmt* stmt_ = nullptr;
};

// Commits on success, rolls back when an exception leaves the scope.
// A transaction, or, inside one, a savepoint: a run's rows can be written by the same calls
// alone (each call its own transaction) or together (one transaction for the whole run).
class Transaction {
 public:
  explicit Transaction(Database& db) : db_(db), nested_(sqlite3_get_autocommit(db.handle()) == 0) {
    db_.exec(nested_ ? "SAVEPOINT nested" : "BEGIN IMMEDIATE");
  }
  ~Transaction() {
    if (!committed_) {
      try {
        db_.exec(nested_ ? "ROLLBACK TO nested; RELEASE nested" : "ROLLBACK");
      } catch (const DatabaseError&) {
      }
    }
  }
  void commit() {
    db_.exec(nested_ ? "RELEASE nested" : "COMMIT");
    committed_ = true;
  }

 private:
  Database& db_;
  bool nested_;
  bool committed_ = false;
};

}  // namespace

std::string utc_now_iso8601() {
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string host_name() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

Database::Database(const std::string& path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) !=
      SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    db_ = nullptr;
    throw DatabaseError("cannot open database '" + path + "': " + msg);
  }
  sqlite3_busy_timeout(db_, 10000);
  try {
    // An existing file must be a robocoop database of this schema version, before anything
    // (even the journal mode) is changed in it.
    bool has_meta = false, has_tables = false;
    {
      Statement q(db_, "SELECT name FROM sqlite_master WHERE type='table'");
      while (q.row()) {
        has_tables = true;
        has_meta = has_meta || q.text(0) == "meta";
      }
    }
    if (has_tables && !has_meta) throw DatabaseError("'" + path + "' is not a robocoop database");
    if (has_meta) {
      Statement q(db_, "SELECT value FROM meta WHERE key='schema_version'");
      const std::string v = q.row() ? q.text(0) : "";
      if (v != std::to_string(kSchemaVersion))
        throw DatabaseError("'" + path + "' has schema version '" + v +
                            "'; this robocoop writes version " + std::to_string(kSchemaVersion));
    }
    exec("PRAGMA journal_mode=WAL");
    exec("PRAGMA synchronous=NORMAL");
    Transaction tx(*this);
    exec(kSchema);
    exec("INSERT OR IGNORE INTO meta(key, value) VALUES('schema_version', '" +
         std::to_string(kSchemaVersion) + "')");
    exec("INSERT OR REPLACE INTO meta(key, value) VALUES('robocoop_version', '" ROBOCOOP_VERSION
         "')");
    tx.commit();
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

Database::~Database() {
  sqlite3_close(db_);
}

void Database::exec(const std::string& sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw DatabaseError("SQLite: " + msg);
  }
}

namespace {

struct ExperimentRow {
  std::string name, kind, plan, created_at, host, robocoop_version;
};

std::int64_t insert_experiment(sqlite3* db, const ExperimentRow& e) {
  Statement(db,
            "INSERT INTO experiments(name, kind, plan, created_at, host, robocoop_version) "
            "VALUES(?,?,?,?,?,?)")
      .bind(1, e.name)
      .bind(2, e.kind)
      .bind(3, e.plan)
      .bind(4, e.created_at)
      .bind(5, e.host)
      .bind(6, e.robocoop_version)
      .step();
  return sqlite3_last_insert_rowid(db);
}

}  // namespace

std::int64_t Database::add_experiment(const std::string& name, const std::string& kind,
                                      const std::string& plan) {
  Transaction tx(*this);
  const std::int64_t id = insert_experiment(
      db_, {name, kind, plan, utc_now_iso8601(), host_name(), std::string(ROBOCOOP_VERSION)});
  tx.commit();
  return id;
}

std::int64_t Database::add_run(std::int64_t experiment, const std::string& scenario,
                               std::uint64_t seed, const std::string& params_json) {
  Transaction tx(*this);
  Statement(db_,
            "INSERT INTO runs(experiment_id, scenario, seed, params, status, started_at) "
            "VALUES(?,?,?,?,'running',?)")
      .bind(1, experiment)
      .bind(2, scenario)
      .bind(3, static_cast<std::int64_t>(seed))
      .bind(4, params_json)
      .bind(5, utc_now_iso8601())
      .step();
  const std::int64_t id = sqlite3_last_insert_rowid(db_);
  tx.commit();
  return id;
}

namespace {

// Every row of `rows` inserted by `sql` in one transaction; bind(statement, row) binds a row.
template <typename Row, typename Bind>
void insert_rows(Database& db, const char* sql, std::span<const Row> rows, Bind&& bind) {
  if (rows.empty()) return;
  Transaction tx(db);
  Statement s(db.handle(), sql);
  for (const Row& r : rows) {
    bind(s, r);
    s.step();
  }
  tx.commit();
}

}  // namespace

void Database::add_agents(std::int64_t run, std::span<const AgentRow> rows) {
  insert_rows(*this, "INSERT INTO agents(run_id, agent, family, model) VALUES(?,?,?,?)", rows,
              [&](Statement& s, const AgentRow& r) {
                s.bind(1, run).bind(2, r.agent).bind(3, r.family).bind(4, r.model);
              });
}

void Database::add_poses(std::int64_t run, std::span<const PoseRow> rows,
                         std::span<const std::string> ids) {
  insert_rows(*this,
              "INSERT INTO poses(run_id, t, agent, x, y, theta, v, w, x_est, y_est, theta_est, "
              "x_ref, y_ref) VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?)",
              rows, [&](Statement& s, const PoseRow& r) {
                s.bind(1, run).bind(2, r.t).bind(3, ids[r.agent]).bind(4, r.x).bind(5, r.y);
                s.bind(6, r.theta).bind(7, r.v).bind(8, r.w).bind(9, r.x_est).bind(10, r.y_est);
                s.bind(11, r.theta_est).bind(12, r.x_ref).bind(13, r.y_ref);
              });
}

void Database::add_events(std::int64_t run, std::span<const EventRow> rows,
                          std::span<const std::string> ids) {
  insert_rows(*this, "INSERT INTO events(run_id, t, agent, kind, detail) VALUES(?,?,?,?,?)", rows,
              [&](Statement& s, const EventRow& r) {
                s.bind(1, run).bind(2, r.t).bind(3, ids[r.agent]).bind(4, r.kind).bind(5, r.detail);
              });
}

void Database::add_decisions(std::int64_t run, std::span<const DecisionRow> rows,
                             std::span<const std::string> ids) {
  insert_rows(*this,
              "INSERT INTO decisions(run_id, t, source, interaction, target, priority, policy) "
              "VALUES(?,?,?,?,?,?,?)",
              rows, [&](Statement& s, const DecisionRow& r) {
                s.bind(1, run).bind(2, r.t).bind(3, ids[r.agent]).bind(4, r.interaction);
                s.bind_text_or_null(5, r.targets).bind(6, r.priority).bind(7, r.policy);
              });
}

void Database::finish_run(std::int64_t run, std::span<const MetricRow> metrics,
                          const std::string& status, double wall_s, const std::string& error) {
  Transaction tx(*this);
  Statement m(db_, "INSERT OR REPLACE INTO metrics(run_id, name, value) VALUES(?,?,?)");
  for (const MetricRow& r : metrics) m.bind(1, run).bind(2, r.name).bind(3, r.value).step();
  Statement(db_, "UPDATE runs SET status=?, finished_at=?, wall_s=?, error=? WHERE id=?")
      .bind(1, status)
      .bind(2, utc_now_iso8601())
      .bind(3, wall_s)
      .bind_text_or_null(4, error)
      .bind(5, run)
      .step();
  tx.commit();
}

std::optional<std::int64_t> Database::find_experiment(const std::string& name,
                                                      const std::string& kind,
                                                      const std::string& plan) {
  Statement s(db_,
              "SELECT id FROM experiments WHERE name=? AND kind=? AND plan=? ORDER BY id DESC "
              "LIMIT 1");
  s.bind(1, name).bind(2, kind).bind(3, plan);
  if (!s.row()) return std::nullopt;
  return s.int64(0);
}

std::vector<RunState> Database::ensure_runs(std::int64_t experiment,
                                            std::span<const PlannedRun> runs) {
  Transaction tx(*this);
  Statement insert(db_,
                   "INSERT OR IGNORE INTO runs(experiment_id, scenario, seed, params, status) "
                   "VALUES(?,?,?,?,'pending')");
  Statement select(db_,
                   "SELECT id, status FROM runs WHERE experiment_id=? AND params=? AND seed=?");
  std::vector<RunState> out;
  out.reserve(runs.size());
  for (const PlannedRun& r : runs) {
    const auto seed = static_cast<std::int64_t>(r.seed);
    insert.bind(1, experiment).bind(2, r.scenario).bind(3, seed).bind(4, r.params_json).step();
    select.bind(1, experiment).bind(2, r.params_json).bind(3, seed);
    if (!select.row()) throw DatabaseError("a run row went missing");
    out.push_back({select.int64(0), select.text(1)});
    select.reset();
  }
  tx.commit();
  return out;
}

void Database::write_run(const RecordedRun& r) {
  // A batch run's rows exist only once it is done, and a done run is not run again: there is
  // nothing of an earlier attempt to delete (and a scan of poses per run would cost).
  Transaction tx(*this);
  add_agents(r.run, r.agents);
  add_poses(r.run, r.poses, r.agent_ids);
  add_events(r.run, r.events, r.agent_ids);
  add_decisions(r.run, r.decisions, r.agent_ids);
  Statement(db_, "UPDATE runs SET started_at=? WHERE id=?")
      .bind(1, r.started_at)
      .bind(2, r.run)
      .step();
  finish_run(r.run, r.metrics, r.status, r.wall_s, r.error);
  tx.commit();
}

ReadOnlyDatabase::ReadOnlyDatabase(const std::string& path) {
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : "out of memory";
    sqlite3_close(db_);
    throw DatabaseError("cannot open database '" + path + "': " + msg);
  }
}

ReadOnlyDatabase::~ReadOnlyDatabase() {
  sqlite3_close(db_);
}

void ReadOnlyDatabase::each(const char* sql, const std::function<void(sqlite3_stmt*)>& row,
                            std::optional<std::int64_t> param) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v2(db_, sql, -1, &st, nullptr) != SQLITE_OK)
    throw DatabaseError(std::string("SQLite: ") + sqlite3_errmsg(db_));
  if (param) sqlite3_bind_int64(st, 1, *param);
  try {
    while (sqlite3_step(st) == SQLITE_ROW) row(st);
  } catch (...) {
    sqlite3_finalize(st);
    throw;
  }
  sqlite3_finalize(st);
}

void check_robocoop_database(const std::string& path) {
  ReadOnlyDatabase db(path);
  std::string version;
  try {
    db.each("SELECT value FROM meta WHERE key='schema_version'", [&](sqlite3_stmt* st) {
      const unsigned char* t = sqlite3_column_text(st, 0);
      version = t ? reinterpret_cast<const char*>(t) : "";
    });
  } catch (const DatabaseError&) {
    throw DatabaseError("'" + path + "' is not a robocoop database");
  }
  if (version != std::to_string(Database::kSchemaVersion))
    throw DatabaseError("'" + path + "' has schema version '" + version +
                        "'; this robocoop reads version " +
                        std::to_string(Database::kSchemaVersion));
}

Database::MergeCount Database::merge_from(const std::string& other) {
  check_robocoop_database(other);
  Statement(db_, "ATTACH DATABASE ? AS other").bind(1, other).step();
  MergeCount count;
  try {
    Transaction tx(*this);
    exec(
        "CREATE TEMP TABLE IF NOT EXISTS merge_map(src INTEGER PRIMARY KEY, dst INTEGER);"
        "CREATE TEMP TABLE IF NOT EXISTS merge_gone(id INTEGER PRIMARY KEY);"
        "DELETE FROM temp.merge_map; DELETE FROM temp.merge_gone;");
    Statement experiments(db_,
                          "SELECT id, name, kind, plan, created_at, host, robocoop_version FROM "
                          "other.experiments ORDER BY id");
    while (experiments.row()) {
      const std::int64_t from = experiments.int64(0);
      const std::string name = experiments.text(1), kind = experiments.text(2),
                        plan = experiments.text(3);
      const std::string created = experiments.text(4), host = experiments.text(5),
                        version = experiments.text(6);
      std::optional<std::int64_t> to;
      {
        Statement find(db_,
                       kind == "batch"
                           ? "SELECT id FROM experiments WHERE name=? AND kind=? AND plan=? ORDER "
                             "BY id LIMIT 1"
                           : "SELECT id FROM experiments WHERE name=? AND kind=? AND plan=? AND "
                             "created_at=? AND host=? ORDER BY id LIMIT 1");
        find.bind(1, name).bind(2, kind).bind(3, plan);
        if (kind != "batch") find.bind(4, created).bind(5, host);
        if (find.row()) to = find.int64(0);
      }
      if (!to) to = insert_experiment(db_, {name, kind, plan, created, host, version});
      Statement runs(
          db_, "SELECT id, params, seed, status FROM other.runs WHERE experiment_id=? ORDER BY id");
      runs.bind(1, from);
      while (runs.row()) {
        const std::int64_t run = runs.int64(0);
        const std::string params = runs.text(1), status = runs.text(3);
        const std::int64_t seed = runs.int64(2);
        std::optional<std::int64_t> here;
        std::string here_status;
        {
          Statement find(
              db_, "SELECT id, status FROM runs WHERE experiment_id=? AND params=? AND seed=?");
          find.bind(1, *to).bind(2, params).bind(3, seed);
          if (find.row()) {
            here = find.int64(0);
            here_status = find.text(1);
          }
        }
        if (here && (here_status == "done" || status != "done")) {
          ++count.kept;
          continue;
        }
        if (here) {
          Statement(db_, "INSERT INTO temp.merge_gone(id) VALUES(?)").bind(1, *here).step();
          exec("DELETE FROM main.runs WHERE id=" + std::to_string(*here));
          ++count.replaced;
        } else {
          ++count.added;
        }
        Statement(
            db_,
            "INSERT INTO main.runs(experiment_id, scenario, seed, params, status, started_at, "
            "finished_at, wall_s, error) SELECT ?, scenario, seed, params, status, started_at, "
            "finished_at, wall_s, error FROM other.runs WHERE id=?")
            .bind(1, *to)
            .bind(2, run)
            .step();
        Statement(db_, "INSERT INTO temp.merge_map(src, dst) VALUES(?, ?)")
            .bind(1, run)
            .bind(2, static_cast<std::int64_t>(sqlite3_last_insert_rowid(db_)))
            .step();
      }
    }
    // The rows, table by table, in one pass each (the row tables have no index on run_id).
    const std::pair<const char*, const char*> tables[] = {
        {"agents", "x.agent, x.family, x.model"},
        {"metrics", "x.name, x.value"},
        {"poses",
         "x.t, x.agent, x.x, x.y, x.theta, x.v, x.w, x.x_est, x.y_est, x.theta_est, x.x_ref, "
         "x.y_ref"},
        {"decisions", "x.t, x.source, x.interaction, x.target, x.priority, x.policy"},
        {"events", "x.t, x.agent, x.kind, x.detail"}};
    for (const auto& [table, qualified] : tables) {
      exec(std::string("DELETE FROM main.") + table +
           " WHERE run_id IN (SELECT id FROM temp.merge_gone)");
      exec(std::string("INSERT INTO main.") + table + " SELECT m.dst, " + qualified +
           " FROM other." + table + " AS x JOIN temp.merge_map AS m ON m.src = x.run_id");
    }
    tx.commit();
  } catch (...) {
    try {
      exec("DETACH DATABASE other");
    } catch (const DatabaseError&) {
    }
    throw;
  }
  exec("DETACH DATABASE other");
  return count;
}

}  // namespace robocoop::experiments
