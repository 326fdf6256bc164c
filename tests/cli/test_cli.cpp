// End-to-end tests of build/robocoop: what a user types, what lands in the database.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "../scratch_folder.hpp"
#include "../sqlite_rows.hpp"

namespace {

namespace fs = std::filesystem;

const std::string kSource = ROBOCOOP_SOURCE_DIR;
const std::string kBinary = ROBOCOOP_BINARY;
const std::string kTriangle = kSource + "/experiments/scenarios/triangle.yaml";

struct Outcome {
  int status = -1;
  std::string out;
  std::string err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class Cli : public robocoop::test_support::ScratchFolderTest {
 protected:
  Cli() : ScratchFolderTest("robocoop-cli") {}

  Outcome robocoop(const std::string& args) const {
    const std::string cmd =
        kBinary + " " + args + " >" + path("out.txt").string() + " 2>" + path("err.txt").string();
    const int raw = std::system(cmd.c_str());
    Outcome o;
    o.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    o.out = slurp(path("out.txt"));
    o.err = slurp(path("err.txt"));
    return o;
  }
};

std::vector<std::string> rows(const fs::path& db, const std::string& sql) {
  return robocoop::test_support::sqlite_rows(db.string(), sql);
}

std::string one(const fs::path& db, const std::string& sql) {
  const auto r = rows(db, sql);
  return r.empty() ? "<none>" : r.front();
}

TEST_F(Cli, RunsTheTriangleDemoIntoTheDatabase) {
  const Outcome o = robocoop("run " + kTriangle + " --db " + path("r.sqlite").string() + " --svg " +
                             path("plot/t.svg").string());
  ASSERT_EQ(o.status, 0) << o.err;
  const fs::path db = path("r.sqlite");
  EXPECT_EQ(one(db, "SELECT value FROM meta WHERE key='schema_version'"), "1");
  EXPECT_EQ(one(db, "SELECT count(*) FROM experiments WHERE kind='run'"), "1");
  EXPECT_EQ(one(db, "SELECT status || '|' || seed || '|' || params FROM runs"), "done|7|{}");
  EXPECT_EQ(one(db, "PRAGMA journal_mode"), "wal");
  EXPECT_EQ(rows(db, "SELECT agent, family, model FROM agents ORDER BY agent"),
            (std::vector<std::string>{"R1|Leader|unicycle", "R2|Follower|unicycle",
                                      "R3|Follower|unicycle"}));
  // Poses every 0.1 s for each robot, with estimates and references.
  const double makespan = std::stod(one(db, "SELECT value FROM metrics WHERE name='makespan_s'"));
  const int samples = std::stoi(one(db, "SELECT count(*) FROM poses WHERE agent='R1'"));
  EXPECT_NEAR(samples, makespan / 0.1 + 1, 2);
  EXPECT_EQ(one(db, "SELECT count(*) FROM poses WHERE x_est IS NULL OR x_ref IS NULL AND t > 1"),
            "0");
  EXPECT_EQ(rows(db, "SELECT agent FROM events WHERE kind='goal_reached'"),
            std::vector<std::string>{"R1"});
  EXPECT_EQ(one(db, "SELECT value FROM metrics WHERE name='goals_reached'"), "1.0");
  EXPECT_EQ(one(db, "SELECT value FROM metrics WHERE name='collisions_robot'"), "0.0");
  EXPECT_EQ(one(db, "SELECT value FROM metrics WHERE name='collisions_obstacle'"), "0.0");
  // Every metric name is one of the contract's; the leader plans, nobody localises yet.
  const std::set<std::string> contract{
      "makespan_s",          "goals_reached",    "robots",           "collisions_robot",
      "collisions_obstacle", "min_separation_m", "min_clearance_m",  "comm_breaks",
      "path_length_m",       "energy_j",         "tracking_rmse_m",  "formation_rmse_m",
      "localisation_rmse_m", "planner_solves",   "planner_failures", "planner_ms_p50",
      "planner_ms_p99",      "cooperations",     "sim_time_s",       "wall_s",
      "realtime_factor",
      // DESIGN.md section 12's
      "makespan_lower_bound_s", "safety_interventions", "deadlocks", "settle_time_s",
      "followers_settled"};
  for (const std::string& name : rows(db, "SELECT name FROM metrics"))
    EXPECT_TRUE(contract.count(name)) << name;
  EXPECT_EQ(one(db, "SELECT count(*) FROM metrics WHERE name LIKE 'planner%'"), "4");
  EXPECT_GT(std::stod(one(db, "SELECT value FROM metrics WHERE name='planner_solves'")), 100.0);
  EXPECT_EQ(one(db, "SELECT value FROM metrics WHERE name='planner_failures'"), "0.0");
  EXPECT_EQ(one(db, "SELECT count(*) FROM metrics WHERE name='localisation_rmse_m'"), "0");
  EXPECT_EQ(one(db, "SELECT count(*) FROM metrics WHERE name='formation_rmse_m'"), "1");
  // The summary table and the plot.
  EXPECT_THAT(o.out, ::testing::HasSubstr("makespan_s"));
  EXPECT_THAT(o.out, ::testing::HasSubstr("formation_rmse_m"));
  const std::string svg = slurp(path("plot/t.svg"));
  EXPECT_THAT(svg, ::testing::StartsWith("<svg"));
  EXPECT_EQ(std::count(svg.begin(), svg.end(), '\n') > 20, true);
  EXPECT_THAT(svg, ::testing::HasSubstr("<polyline"));
  EXPECT_THAT(svg, ::testing::HasSubstr("<title>R2</title>"));
  EXPECT_THAT(svg, ::testing::HasSubstr("<title>O2</title>"));
}

TEST_F(Cli, AppendsRunsToAnExistingDatabase) {
  const std::string db = path("r.sqlite").string();
  ASSERT_EQ(robocoop("run " + kTriangle + " --quiet --db " + db).status, 0);
  ASSERT_EQ(robocoop("run " + kTriangle + " --quiet --seed 8 --db " + db).status, 0);
  EXPECT_EQ(rows(db, "SELECT id, experiment_id, seed, status FROM runs ORDER BY id"),
            (std::vector<std::string>{"1|1|7|done", "2|2|8|done"}));
}

// Everything but the timings must be the same, bit for bit.
std::vector<std::string> content(const fs::path& db) {
  std::vector<std::string> all;
  for (const char* sql :
       {"SELECT t, agent, x, y, theta, v, w, x_est, y_est, theta_est, x_ref, y_ref FROM poses "
        "ORDER BY rowid",
        "SELECT t, agent, kind, detail FROM events ORDER BY rowid",
        "SELECT name, value FROM metrics WHERE name NOT IN ('wall_s', 'realtime_factor', "
        "'planner_ms_p50', "
        "'planner_ms_p99') "
        "ORDER BY name"}) {
    for (std::string& r : rows(db, std::string(sql))) all.push_back(std::move(r));
  }
  return all;
}

TEST_F(Cli, SameScenarioAndSeedGiveIdenticalRows) {
  ASSERT_EQ(robocoop("run " + kTriangle + " --quiet --db " + path("a.sqlite").string()).status, 0);
  ASSERT_EQ(robocoop("run " + kTriangle + " --quiet --db " + path("b.sqlite").string()).status, 0);
  const auto a = content(path("a.sqlite"));
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, content(path("b.sqlite")));
  // A different seed changes the noise, hence the rows.
  ASSERT_EQ(
      robocoop("run " + kTriangle + " --quiet --seed 99 --db " + path("c.sqlite").string()).status,
      0);
  EXPECT_NE(a, content(path("c.sqlite")));
}

TEST_F(Cli, ThreadCountDoesNotChangeTheResults) {
  // Enough robots for the worker pool to split them between threads.
  const fs::path sc = write("crowd.yaml", R"yaml(
robocoop: 1
name: crowd
seed: 3
duration: 4
world: { bounds: { min: [-20, -20], max: [20, 20] },
         obstacles: [ { id: O1, circle: { center: [0, 0], radius: 1.5 } } ] }
radio: { range: 5, latency: 0.03, loss: 0.2 }
families: { Robot: { sensors: { range: { beams: 16 } } } }
agents:
  - { group: C, family: Robot, count: 60, layout: circle, center: [0, 0], radius: 12, goals: antipodal }
  - { group: X, family: Robot, count: 40, layout: random, area: { min: [-18, 14], max: [18, 18] }, goals: random }
)yaml");
  ASSERT_EQ(
      robocoop("run " + sc.string() + " --quiet --threads 1 --db " + path("one.sqlite").string())
          .status,
      0);
  ASSERT_EQ(
      robocoop("run " + sc.string() + " --quiet --threads 2 --db " + path("two.sqlite").string())
          .status,
      0);
  ASSERT_EQ(
      robocoop("run " + sc.string() + " --quiet --threads 3 --db " + path("three.sqlite").string())
          .status,
      0);
  const auto one_thread = content(path("one.sqlite"));
  EXPECT_GT(one_thread.size(), 100u * 40u);
  EXPECT_EQ(one_thread, content(path("two.sqlite")));
  EXPECT_EQ(one_thread, content(path("three.sqlite")));
}

TEST_F(Cli, BadScenarioIsRefusedWithItsLocationAndWritesNothing) {
  const fs::path sc = write("bad.yaml",
                            "robocoop: 1\nname: bad\nfamilies:\n  Robot: { radius: -0.2 }\n"
                            "agents:\n  - { id: R1, family: Robot, pose: [0, 0] }\n");
  const Outcome o = robocoop("run " + sc.string() + " --db " + path("r.sqlite").string() +
                             " --svg " + path("r.svg").string());
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, ::testing::HasSubstr(sc.string() +
                                          ":4:20: error: 'families.Robot.radius' must be > 0"));
  EXPECT_FALSE(fs::exists(path("r.sqlite")));
  EXPECT_FALSE(fs::exists(path("r.svg")));
}

TEST_F(Cli, BadSetIsRefusedWithItsLocation) {
  const Outcome o = robocoop("run " + kTriangle + " --set families.Leader.radius=big --db " +
                             path("r.sqlite").string());
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, ::testing::MatchesRegex("--set:1:[0-9]+: error: .*must be a number.*\n"));
  EXPECT_FALSE(fs::exists(path("r.sqlite")));
}

TEST_F(Cli, RefusesADatabaseThatIsNotOurs) {
  {
    sqlite3* h = nullptr;
    sqlite3_open(path("other.sqlite").c_str(), &h);
    sqlite3_exec(h, "CREATE TABLE mine(x); INSERT INTO mine VALUES(42);", nullptr, nullptr,
                 nullptr);
    sqlite3_close(h);
  }
  const Outcome o = robocoop("run " + kTriangle + " --quiet --db " + path("other.sqlite").string());
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, ::testing::HasSubstr("not a robocoop database"));
  EXPECT_EQ(rows(path("other.sqlite"), "SELECT name FROM sqlite_master"),
            std::vector<std::string>{"mine"});
}

TEST_F(Cli, MissingFileAndBadArgumentsExitWithTwo) {
  EXPECT_EQ(robocoop("run " + path("nope.yaml").string()).status, 2);
  EXPECT_EQ(robocoop("run").status, 2);
  EXPECT_EQ(robocoop("frobnicate").status, 2);
  EXPECT_EQ(robocoop("run " + kTriangle + " --threads 0").status, 2);
}

TEST_F(Cli, CollisionsAreRecordedAndTheRunGoesOn) {
  // Two robots that do not avoid anything, driven at each other (no safety layer either).
  const fs::path sc = write("crash.yaml", R"yaml(
robocoop: 1
name: crash
duration: 20
families:
  Blind: { planner: { method: reactive, k_obstacle: 0, k_robot: 0 }, safety: { method: none } }
agents:
  - { id: A, family: Blind, pose: [0, 0, 0], goal: [4, 0] }
  - { id: B, family: Blind, pose: [4, 0, 3.14159], goal: [0, 0] }
  - { id: C, family: Blind, pose: [0, 3, 0], goal: [2, 3] }
)yaml");
  const Outcome o = robocoop("run " + sc.string() + " --quiet --db " + path("r.sqlite").string());
  ASSERT_EQ(o.status, 0) << o.err;
  const fs::path db = path("r.sqlite");
  EXPECT_EQ(rows(db, "SELECT agent, kind, detail FROM events WHERE kind='collision'"),
            std::vector<std::string>{"A|collision|robot B"});
  EXPECT_EQ(one(db, "SELECT value FROM metrics WHERE name='collisions_robot'"), "1.0");
  // C still reaches its goal; A and B do not, so there is no makespan.
  EXPECT_EQ(rows(db, "SELECT agent FROM events WHERE kind='goal_reached'"),
            std::vector<std::string>{"C"});
  EXPECT_EQ(one(db, "SELECT count(*) FROM metrics WHERE name='makespan_s'"), "0");
  EXPECT_EQ(one(db, "SELECT status FROM runs"), "done");
  // After the collision, A and B stay where they stopped.
  EXPECT_EQ(one(db,
                "SELECT count(DISTINCT x) FROM poses WHERE agent='A' AND t > "
                "(SELECT t FROM events WHERE kind='collision') + 0.2"),
            "1");
}

TEST_F(Cli, CheckValidatesAndExplains) {
  Outcome o = robocoop("check " + kTriangle);
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_THAT(o.out, ::testing::HasSubstr("ok (scenario 'triangle-formation', 3 robots)"));
  o = robocoop("check --explain " + kTriangle);
  EXPECT_EQ(o.status, 0);
  EXPECT_THAT(o.out, ::testing::HasSubstr("families.Leader.limits.v_max"));
  EXPECT_THAT(o.out, ::testing::HasSubstr("(file; default 0.5)"));
  EXPECT_THAT(o.out, ::testing::HasSubstr("timing.physics_dt"));
  o = robocoop("check --explain");
  EXPECT_EQ(o.status, 0);
  EXPECT_THAT(o.out, ::testing::HasSubstr("families.<family>.planner.method"));
  EXPECT_THAT(o.out, ::testing::HasSubstr("= flatness-bspline"));
  EXPECT_THAT(o.out, ::testing::HasSubstr("radio.range"));
  const fs::path bad = write("bad.yaml",
                             "robocoop: 1\nname: x\nfamilies: { R: {} }\nagents:\n  - { id: A, "
                             "family: Q, pose: [0, 0] }\n");
  o = robocoop("check " + kTriangle + " " + bad.string());
  EXPECT_EQ(o.status, 2);
  EXPECT_THAT(o.err, ::testing::HasSubstr(bad.string() + ":5:22: error: unknown family 'Q'"));
  EXPECT_EQ(robocoop("check " + write("x.txt", "hello").string()).status, 2);
}

TEST_F(Cli, CorridorRecordsDecisionsAndCountsCooperations) {
  const std::string sc = kSource + "/experiments/scenarios/corridor.yaml";
  const Outcome o = robocoop("run " + sc + " --db " + path("r.sqlite").string());
  ASSERT_EQ(o.status, 0) << o.err;
  const fs::path db = path("r.sqlite");
  // Every robot's update interactions, every strategy period, and its own decisions.
  EXPECT_EQ(one(db, "SELECT count(DISTINCT source) FROM decisions WHERE interaction = 'Localise'"),
            "16");
  EXPECT_EQ(one(db, "SELECT DISTINCT policy FROM decisions WHERE interaction = 'Perceive'"),
            "UPDATE");
  EXPECT_EQ(
      one(db,
          "SELECT count(*) FROM decisions WHERE interaction = 'Localise' AND target IS NOT NULL"),
      "0");
  const int cooperate =
      std::stoi(one(db, "SELECT count(*) FROM decisions WHERE interaction = 'Cooperate'"));
  EXPECT_GT(cooperate, 0);
  EXPECT_EQ(one(db,
                "SELECT count(*) FROM decisions WHERE interaction = 'Cooperate' AND "
                "(target IS NULL OR policy != 'BEST:satisfaction' OR priority != 20)"),
            "0");
  // Each Cooperate decision started a cooperation: the metric counts them, the events say so.
  EXPECT_EQ(one(db, "SELECT CAST(value AS INTEGER) FROM metrics WHERE name = 'cooperations'"),
            std::to_string(cooperate));
  EXPECT_EQ(one(db, "SELECT count(*) FROM events WHERE kind = 'cooperation_start'"),
            std::to_string(cooperate));
  EXPECT_THAT(o.out, ::testing::HasSubstr("cooperations"));
  // A decision's target is a robot of the run.
  EXPECT_EQ(one(db,
                "SELECT count(*) FROM decisions d WHERE target IS NOT NULL AND "
                "NOT EXISTS (SELECT 1 FROM agents a WHERE a.agent = d.target)"),
            "0");
}

// The scenarios shown in the README and the docs are real: each one checks.

TEST_F(Cli, DocumentedScenariosCheck) {
  for (const std::string doc : {"README.md", "docs/scenarios.md"}) {
    const std::string text = slurp(kSource + "/" + doc);
    const std::string open = "```yaml\n", close = "```";
    int n = 0;
    for (std::size_t at = text.find(open); at != std::string::npos; at = text.find(open, at)) {
      at += open.size();
      const std::size_t end = text.find(close, at);
      ASSERT_NE(end, std::string::npos) << doc;
      const fs::path sc = write("doc" + std::to_string(n++) + ".yaml", text.substr(at, end - at));
      const Outcome o = robocoop("check " + sc.string());
      EXPECT_EQ(o.status, 0) << doc << " block " << n << ":\n" << o.err;
    }
    EXPECT_GT(n, 0) << doc;
  }
}

// The strategy files shown in the README check, and a scenario runs them.
TEST_F(Cli, DocumentedStrategyFilesCheck) {
  const std::string text = slurp(kSource + "/README.md");
  for (const std::string name : {"my.interactions", "my.matrix"}) {
    const std::string open = "```\n; " + name;
    const std::size_t at = text.find(open);
    ASSERT_NE(at, std::string::npos) << name;
    const std::size_t end = text.find("```", at + 4);
    write(name, text.substr(at + 4, end - at - 4));
  }
  Outcome o =
      robocoop("check " + path("my.interactions").string() + " " + path("my.matrix").string());
  EXPECT_EQ(o.status, 0) << o.err;
  const fs::path sc = write("uses.yaml", R"yaml(
robocoop: 1
name: uses-my-strategy
duration: 5
families: { Robot: {} }
agents:
  - { id: A, family: Robot, pose: [0, 0, 0], goal: [4, 0] }
  - { id: B, family: Robot, pose: [2, 1, 0], goal: [4, 4] }
ioda: { interactions: my.interactions, matrix: my.matrix }
)yaml");
  o = robocoop("run " + sc.string() + " --quiet --db " + path("r.sqlite").string());
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(rows(path("r.sqlite"),
                 "SELECT DISTINCT interaction FROM decisions WHERE interaction = 'Perceive'"),
            std::vector<std::string>{"Perceive"});
}

TEST_F(Cli, EveryShippedScenarioChecks) {
  for (const auto& entry : fs::directory_iterator(kSource + "/experiments/scenarios")) {
    if (entry.path().extension() != ".yaml") continue;
    const Outcome o = robocoop("check " + entry.path().string());
    EXPECT_EQ(o.status, 0) << entry.path() << "\n" << o.err;
  }
}

// Batches: a plan into one database, -j, a kill -9 and a resume, bad plans, failures.

std::string batch_plan(const std::string& name, const std::string& body) {
  return "robocoop-batch: 1\nname: " + name + "\nscenario: " + kTriangle + "\n" + body;
}

TEST_F(Cli, BatchRunsAPlanAndResumesAfterKill9) {
  const fs::path plan =
      write("p.yaml", batch_plan("tri",
                                 "seeds: { from: 1, count: 6 }\n"
                                 "sweep: { families.Leader.limits.v_max: [0.3, 0.35, 0.4, 0.45] }\n"
                                 "record: { every: 0.5 }\n"));
  const fs::path db = path("b.sqlite");
  // Killed at once, mid-batch: whatever was committed is whole.
  const std::string cmd = kBinary + " batch " + plan.string() + " --db " + db.string() +
                          " -j 2 >/dev/null 2>&1 & pid=$!; sleep 0.7; kill -9 $pid; wait $pid";
  std::system(cmd.c_str());
  ASSERT_TRUE(fs::exists(db));
  EXPECT_EQ(one(db, "PRAGMA integrity_check"), "ok");
  const int before = std::stoi(one(db, "SELECT count(*) FROM runs WHERE status='done'"));
  EXPECT_LT(before, 24) << "the kill came after the end: this machine is faster than the test";
  // A done run has its metrics; nothing else has any.
  EXPECT_EQ(
      one(db,
          "SELECT count(*) FROM metrics m JOIN runs r ON r.id = m.run_id WHERE r.status != 'done'"),
      "0");
  const Outcome o = robocoop("batch " + plan.string() + " --db " + db.string() + " -j 2 --resume");
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(o.err, "") << "no progress line when stderr is not a terminal";
  if (before > 0) {  // (on a slow machine, e.g. under sanitizers, none may have finished yet)
    EXPECT_NE(o.out.find(std::to_string(before) + " already done"), std::string::npos) << o.out;
  }
  EXPECT_EQ(one(db, "SELECT count(*) FROM runs"), "24");
  EXPECT_EQ(one(db, "SELECT count(*) FROM runs WHERE status='done'"), "24");
  EXPECT_EQ(one(db, "SELECT count(DISTINCT params || seed) FROM runs"), "24");
  EXPECT_EQ(one(db, "SELECT count(*) FROM experiments WHERE kind='batch'"), "1");
  EXPECT_EQ(one(db, "SELECT count(DISTINCT run_id) FROM metrics"), "24");
  EXPECT_EQ(one(db, "PRAGMA integrity_check"), "ok");
  EXPECT_EQ(robocoop("check " + plan.string()).status, 0);
}

TEST_F(Cli, BatchBadPlanWritesNothingAndSaysWhere) {
  const fs::path plan =
      write("bad.yaml", batch_plan("bad", "seeds: [1]\nsweep: { radio.loss: [0.1, 2.0] }\n"));
  const Outcome o = robocoop("batch " + plan.string() + " --db " + path("b.sqlite").string());
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find(plan.string() + ":5:"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(path("b.sqlite")));
  EXPECT_EQ(robocoop("check " + plan.string()).status, 2);
  const fs::path good = write("good.yaml", batch_plan("good", "seeds: [1]\n"));
  EXPECT_EQ(
      robocoop("batch " + good.string() + " --db " + path("b.sqlite").string() + " --shard 2/2")
          .status,
      2);
  EXPECT_FALSE(fs::exists(path("b.sqlite")));
}

TEST_F(Cli, BatchBadPathsAndForeignFilesAreBadInputAndStayUntouched) {
  const fs::path plan = write("p.yaml", batch_plan("paths", "seeds: [1]\n"));
  write("afile", "x");
  Outcome o = robocoop("batch " + plan.string() + " --db " + path("afile/x.sqlite").string());
  EXPECT_EQ(o.status, 2) << o.err;
  EXPECT_NE(o.err.find(":1:1: error:"), std::string::npos) << o.err;
  // A SQLite file of someone else's: refused before anything in it changes (not even WAL).
  ASSERT_EQ(
      std::system(("sqlite3 " + path("foreign.sqlite").string() + " 'CREATE TABLE t(a)'").c_str()),
      0);
  o = robocoop("batch " + plan.string() + " --db " + path("foreign.sqlite").string());
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find("is not a robocoop database"), std::string::npos) << o.err;
  EXPECT_EQ(one(path("foreign.sqlite"), "PRAGMA journal_mode"), "delete");
  // An output that cannot be written is a failure, said so, not a success.
  ASSERT_EQ(
      robocoop("batch " + plan.string() + " --db " + path("b.sqlite").string() + " --quiet").status,
      0);
  o = robocoop("report " + path("b.sqlite").string() + " --csv " + path("afile/r.csv").string());
  EXPECT_NE(o.status, 0);
  EXPECT_FALSE(o.err.empty());
}

TEST_F(Cli, BatchWithFailedRunsExitsOne) {
  const fs::path plan = write("t.yaml", batch_plan("slow", "seeds: [1, 2]\ntimeout: 0.001\n"));
  const Outcome o = robocoop("batch " + plan.string() + " --db " + path("b.sqlite").string());
  EXPECT_EQ(o.status, 1) << o.err;
  EXPECT_EQ(one(path("b.sqlite"), "SELECT count(*) FROM runs WHERE status='failed'"), "2");
}

TEST_F(Cli, BatchShardsFromSlurm) {
  const fs::path plan =
      write("s.yaml", batch_plan("s",
                                 "seeds: { from: 1, count: 5 }\nrecord: { poses: false }\n"
                                 "sweep: { duration: [2] }\n"));
  for (int k = 0; k < 2; ++k) {
    const std::string cmd = "SLURM_ARRAY_TASK_ID=" + std::to_string(k) +
                            " SLURM_ARRAY_TASK_COUNT=2 " + kBinary + " batch " + plan.string() +
                            " --db " + path("s" + std::to_string(k) + ".sqlite").string() +
                            " --quiet";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
  }
  EXPECT_EQ(rows(path("s0.sqlite"), "SELECT seed FROM runs ORDER BY seed"),
            (std::vector<std::string>{"1", "3", "5"}));
  EXPECT_EQ(rows(path("s1.sqlite"), "SELECT seed FROM runs ORDER BY seed"),
            (std::vector<std::string>{"2", "4"}));
  EXPECT_EQ(one(path("s1.sqlite"), "SELECT count(*) FROM poses"), "0");
}

TEST_F(Cli, MergeRefusesBadInputAndWritesNothing) {
  const fs::path plan =
      write("p.yaml", batch_plan("m", "seeds: [1, 2]\nsweep: { duration: [2] }\n"));
  ASSERT_EQ(
      robocoop("batch " + plan.string() + " --db " + path("a.sqlite").string() + " --quiet").status,
      0);
  write("junk.sqlite", "not a database");
  Outcome o = robocoop("merge " + path("m.sqlite").string() + " " + path("a.sqlite").string() +
                       " " + path("junk.sqlite").string());
  EXPECT_EQ(o.status, 2);
  EXPECT_NE(o.err.find(path("junk.sqlite").string() + ":1:1: error:"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(path("m.sqlite")));
  o = robocoop("merge " + path("m.sqlite").string() + " " + path("nowhere.sqlite").string());
  EXPECT_EQ(o.status, 2);
  EXPECT_FALSE(fs::exists(path("m.sqlite")));
  o = robocoop("merge " + path("m.sqlite").string() + " " + path("a.sqlite").string());
  EXPECT_EQ(o.status, 0) << o.err;
  EXPECT_EQ(one(path("m.sqlite"), "SELECT count(*) FROM runs WHERE status='done'"), "2");
  EXPECT_EQ(robocoop("merge " + path("a.sqlite").string() + " " + path("a.sqlite").string()).status,
            2);
}

TEST_F(Cli, ReportPrintsWritesCsvAndPlotsARun) {
  const fs::path plan =
      write("p.yaml", batch_plan("rep", "seeds: [1, 2]\nsweep: { duration: [3, 4] }\n"));
  ASSERT_EQ(
      robocoop("batch " + plan.string() + " --db " + path("a.sqlite").string() + " --quiet").status,
      0);
  Outcome o =
      robocoop("report " + path("a.sqlite").string() + " --csv " + path("out/r.csv").string());
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(o.out.find("experiment 1 (rep)"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("{\"duration\":3.0}: 2 runs"), std::string::npos) << o.out;
  const std::string csv = slurp(path("out/r.csv"));
  EXPECT_NE(csv.find("sim_time_s,2,3,0,3,3"), std::string::npos) << csv;
  o = robocoop("report " + path("a.sqlite").string() + " --run 2 --svg " + path("plots").string());
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(slurp(path("plots/run-2.svg")).find("<svg"), std::string::npos);
  o = robocoop("report " + path("a.sqlite").string() + " --svg " + path("sweep").string());
  ASSERT_EQ(o.status, 0) << o.err;
  EXPECT_NE(
      slurp(path("sweep/experiment-1-duration.svg")).find("class=\"metric\" id=\"sim_time_s\""),
      std::string::npos);
  EXPECT_EQ(robocoop("report " + path("a.sqlite").string() + " --run 99").status, 2);
  write("junk.sqlite", "not a database");
  EXPECT_EQ(robocoop("report " + path("junk.sqlite").string()).status, 2);
}

TEST_F(Cli, BatchShowsProgressOnATerminal) {
  const fs::path plan =
      write("p.yaml", batch_plan("tty", "seeds: [1, 2, 3]\nsweep: { duration: [2] }\n"));
  // script(1) gives the batch a terminal; its output is the terminal's. (It is in bsdutils,
  // which Debian marks Essential: always there.)
  const std::string cmd = "script -qec \"" + kBinary + " batch " + plan.string() + " --db " +
                          path("b.sqlite").string() + " -j 1\" /dev/null > " +
                          path("tty.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string tty = slurp(path("tty.txt"));
  EXPECT_NE(tty.find("\rtty: 0/3 done, 0 failed"), std::string::npos) << tty;
  EXPECT_NE(tty.find("\rtty: 3/3 done, 0 failed"), std::string::npos) << tty;
  EXPECT_NE(tty.find("ETA"), std::string::npos) << tty;
}

// The replay in a real browser: Debian's headless Chromium loads the file (no network), plays
// it (#play), and two screenshots at different times differ: the drawing moves.
TEST_F(Cli, HtmlReplayPlaysInHeadlessChromium) {
  const Outcome o =
      robocoop("run " + kTriangle + " --quiet --html " + path("replay.html").string());
  ASSERT_EQ(o.status, 0) << o.err;
  ASSERT_GT(fs::file_size(path("replay.html")), 10000u);
  std::string chromium;
  for (const char* c : {"chromium", "chromium-browser", "google-chrome"})
    if (std::system(("command -v " + std::string(c) + " >/dev/null 2>&1").c_str()) == 0) {
      chromium = c;
      break;
    }
  if (chromium.empty())
    GTEST_SKIP() << "no Chromium on this machine: the replay was written but not played "
                    "(.ci/run installs Debian's chromium; scripts/bootstrap.sh chromium does too)";
  const auto shot = [&](int budget_ms, const std::string& png) {
    const std::string cmd =
        "timeout 120 " + chromium +
        " --headless=new --no-sandbox --disable-gpu --hide-scrollbars "
        "--no-first-run --user-data-dir=" +
        path("profile").string() +
        " --window-size=900,600 --virtual-time-budget=" + std::to_string(budget_ms) +
        " --screenshot=" + path(png).string() + " file://" + path("replay.html").string() +
        "#play >/dev/null 2>&1";
    std::system(cmd.c_str());
    return fs::exists(path(png)) ? slurp(path(png)) : std::string();
  };
  const std::string early = shot(300, "early.png"), late = shot(4000, "late.png");
  ASSERT_FALSE(early.empty()) << "Chromium wrote no screenshot";
  ASSERT_FALSE(late.empty()) << "Chromium wrote no screenshot";
  EXPECT_EQ(early.rfind("\x89PNG", 0), 0u);
  EXPECT_NE(early, late) << "the replay did not move between the two frames";
}

}  // namespace
