// Batch plans and batches: sweep expansion in order, errors located in the plan, shards that
// partition the runs, resume after a crash without loss or duplicates, failed runs recorded,
// results independent of the number of jobs.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "../sqlite_rows.hpp"
#include "robocoop/experiments/batch.hpp"
#include "robocoop/experiments/database.hpp"
#include "robocoop/experiments/report.hpp"
#include "robocoop/experiments/sweep_plot.hpp"

namespace robocoop::experiments {
namespace {

namespace fs = std::filesystem;

constexpr const char* kScenario = R"(robocoop: 1
name: short
duration: 15
families:
  Robot: { limits: { v_max: 0.5 } }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [2, 0] }
  - { id: R2, family: Robot, pose: [0, 2, 0], goal: [2, 2] }
)";

class Batch : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("robocoop-batch-" + std::string(info->name()) + "-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "scenarios");
    std::ofstream(dir_ / "scenarios" / "short.yaml") << kScenario;
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string plan(const std::string& body) const {
    const fs::path p = dir_ / "plan.yaml";
    std::ofstream(p) << "robocoop-batch: 1\nname: sweep\nscenario: scenarios/short.yaml\n" << body;
    return p.string();
  }
  std::string db() const { return (dir_ / "out" / "b.sqlite").string(); }
  fs::path dir_;
};

std::vector<std::string> query(const std::string& db, const std::string& sql) {
  return test_support::sqlite_rows(db, sql);
}

void exec(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  sqlite3_open(db.c_str(), &h);
  char* err = nullptr;
  EXPECT_EQ(sqlite3_exec(h, sql.c_str(), nullptr, nullptr, &err), SQLITE_OK) << (err ? err : "");
  sqlite3_free(err);
  sqlite3_close(h);
}

// The plan-file diagnostics of a plan that must not load.
std::vector<Diagnostic> plan_errors(const std::string& file) {
  try {
    load_batch_plan(file);
  } catch (const InputError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "the plan loaded";
  return {};
}

TEST_F(Batch, SweepExpandsAsACartesianProductFirstKeySlowestSeedsInnermost) {
  const BatchPlan p =
      load_batch_plan(plan("seeds: [3, 9]\n"
                           "sweep:\n"
                           "  families.Robot.limits.v_max: [0.3, 0.4]\n"
                           "  agents.R2.goal: [[2, 2], [3, 2], [4, 2]]\n"
                           "record: { every: 0.5, poses: false }\n"));
  ASSERT_EQ(p.runs.size(), 2u * 3u * 2u);
  EXPECT_EQ(p.name, "sweep");
  EXPECT_FALSE(p.record_poses);
  EXPECT_EQ(fs::path(p.scenario_file), (dir_ / "scenarios" / "short.yaml").lexically_normal());
  for (std::size_t i = 0; i < p.runs.size(); ++i) {
    const BatchRun& r = p.runs[i];
    EXPECT_EQ(r.index, i);
    EXPECT_EQ(r.seed, i % 2 == 0 ? 3u : 9u);
    const Scenario sc = load_batch_run(p, r);
    EXPECT_EQ(sc.seed, r.seed);
    const double v = i / 6 == 0 ? 0.3 : 0.4;
    const double gx = 2.0 + static_cast<double>(i / 2 % 3);
    EXPECT_EQ(sc.families[0].robot.limits.v_max, v) << i;
    EXPECT_EQ(sc.agents[1].goal->x(), gx) << i;
    EXPECT_EQ(sc.record_every, 0.5);
    // runs.params holds the sweep point (not the plan's record settings), as JSON.
    const nlohmann::json params = nlohmann::json::parse(r.params_json);
    EXPECT_EQ(params.size(), 2u) << r.params_json;
    EXPECT_EQ(params["families.Robot.limits.v_max"].get<double>(), v);
    EXPECT_EQ(params["agents.R2.goal"][0].get<double>(), gx);
  }
  // Seeds as a range; no sweep: one point.
  EXPECT_EQ(load_batch_plan(plan("seeds: { from: 10, count: 4 }\n")).runs.back().seed, 13u);
}

TEST_F(Batch, PlanErrorsAreLocatedInThePlan) {
  // A sweep value the scenario refuses is reported where the plan gives it.
  auto d = plan_errors(plan("seeds: [1]\nsweep:\n  families.Robot.limits.v_max: [0.3, -1]\n"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].where.file, (dir_ / "plan.yaml").string());
  EXPECT_EQ(d[0].where.line, 6);
  EXPECT_EQ(d[0].where.column, 38);
  EXPECT_NE(d[0].message.find("sweep 'families.Robot.limits.v_max'"), std::string::npos)
      << d[0].message;
  // A path that names no setting.
  d = plan_errors(plan("seeds: [1]\nsweep:\n  families.Robot.limits.v_mx: [0.3]\n"));
  ASSERT_FALSE(d.empty());
  EXPECT_EQ(d[0].where.line, 6);
  // The plan's own keys.
  d = plan_errors(plan("seeds: [1, 1]\n"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].message.find("twice"), std::string::npos);
  EXPECT_EQ(d[0].where.line, 4);
  d = plan_errors(plan("seeds: [1]\nsweep: { radio.loss: [0.1, 0.1] }\n"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].message.find("twice"), std::string::npos);
  EXPECT_FALSE(plan_errors(plan("sweep: { radio.loss: [0.1] }\n")).empty());  // no seeds
  // Equal as numbers is the same run: 1 and 1.0.
  d = plan_errors(plan("seeds: [1]\nsweep: { duration: [1, 1.0] }\n"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].message.find("twice"), std::string::npos);
  // The seeds are the plan's, not a sweep's; a key must be a path.
  d = plan_errors(plan("seeds: [1]\nsweep: { seed: [5, 6] }\n"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].message.find("'seeds'"), std::string::npos) << d[0].message;
  d = plan_errors(plan("seeds: [1]\nsweep: { [a, b]: [1] }\n"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_NE(d[0].message.find("path into the scenario"), std::string::npos) << d[0].message;
  EXPECT_FALSE(plan_errors(plan("seeds: [1]\nsweep: { radio.loss: [] }\n")).empty());
  EXPECT_FALSE(plan_errors(plan("seeds: [1]\nspeed: 3\n")).empty());  // unknown key
  {
    std::ofstream(dir_ / "plan.yaml")
        << "robocoop-batch: 2\nname: x\nscenario: scenarios/short.yaml\nseeds: [1]\n";
    d = plan_errors((dir_ / "plan.yaml").string());
    ASSERT_FALSE(d.empty());
    EXPECT_EQ(d[0].where.line, 1);
  }
  {
    std::ofstream(dir_ / "plan.yaml")
        << "robocoop-batch: 1\nname: x\nscenario: nowhere.yaml\nseeds: [1]\n";
    d = plan_errors((dir_ / "plan.yaml").string());
    ASSERT_EQ(d.size(), 1u);
    EXPECT_EQ(d[0].where.line, 3);
  }
}

TEST_F(Batch, ShardsPartitionTheRuns) {
  EXPECT_FALSE(parse_shard("3/3"));
  EXPECT_FALSE(parse_shard("1/0"));
  EXPECT_FALSE(parse_shard("-1/2"));
  EXPECT_FALSE(parse_shard("a/b"));
  EXPECT_FALSE(parse_shard("1"));
  for (std::size_t n = 1; n <= 5; ++n) {
    std::vector<int> hits(23, 0);
    for (std::size_t k = 0; k < n; ++k) {
      const auto s = parse_shard(std::to_string(k) + "/" + std::to_string(n));
      ASSERT_TRUE(s);
      for (std::size_t i = 0; i < hits.size(); ++i) hits[i] += s->selects(i) ? 1 : 0;
    }
    for (int h : hits) EXPECT_EQ(h, 1) << n;
  }
}

// Metrics that depend on the machine, not on the run.
const char* const kDeterministic =
    "SELECT r.params, r.seed, m.name, m.value FROM runs r JOIN metrics m ON m.run_id = r.id "
    "WHERE m.name NOT IN ('wall_s', 'realtime_factor', 'planner_ms_p50', 'planner_ms_p99') "
    "ORDER BY 1, 2, 3";

TEST_F(Batch, RunsEveryRunOnceAndTheJobCountChangesNothing) {
  const BatchPlan p =
      load_batch_plan(plan("seeds: [1, 2]\nsweep: { families.Robot.limits.v_max: [0.3, 0.5] }\n"));
  BatchOptions one;
  one.jobs = 1;
  std::vector<BatchProgress> seen;
  one.progress = [&](const BatchProgress& pr) { seen.push_back(pr); };
  const BatchOutcome a = run_batch(p, db(), one);
  EXPECT_EQ(a.done, 4u);
  EXPECT_EQ(a.failed, 0u);
  ASSERT_EQ(seen.size(), 5u);
  EXPECT_EQ(seen.back().done, 4u);
  EXPECT_EQ(seen.back().total, 4u);
  const std::string other = (dir_ / "other.sqlite").string();
  BatchOptions three;
  three.jobs = 3;
  run_batch(p, other, three);
  EXPECT_EQ(query(db(), kDeterministic), query(other, kDeterministic));
  EXPECT_EQ(query(db(), "SELECT count(*) FROM poses"), query(other, "SELECT count(*) FROM poses"));
  EXPECT_EQ(query(db(), "SELECT DISTINCT status FROM runs"), std::vector<std::string>{"done"});
  EXPECT_EQ(query(db(), "SELECT kind, name FROM experiments"),
            std::vector<std::string>{"batch|sweep"});
  EXPECT_EQ(query(db(), "SELECT count(*) FROM agents"), std::vector<std::string>{"8"});
}

TEST_F(Batch, ResumeAfterACrashRunsOnlyWhatIsNotDoneAndDuplicatesNothing) {
  const BatchPlan p = load_batch_plan(
      plan("seeds: { from: 1, count: 3 }\nsweep: { families.Robot.limits.v_max: [0.3, 0.5] }\n"));
  run_batch(p, db(), {});
  const auto before = query(db(), kDeterministic);
  // A crash: two runs never committed (their rows absent, their rows pending or running).
  exec(db(),
       "UPDATE runs SET status='running', finished_at=NULL WHERE id IN (2, 5);"
       "UPDATE runs SET status='pending' WHERE id = 4;"
       "DELETE FROM metrics WHERE run_id IN (2, 4, 5); DELETE FROM poses WHERE run_id IN (2, 4, 5);"
       "DELETE FROM events WHERE run_id IN (2, 4, 5); DELETE FROM agents WHERE run_id IN (2, 4, "
       "5);");
  BatchOptions resume;
  resume.resume = true;
  const BatchOutcome o = run_batch(p, db(), resume);
  EXPECT_EQ(o.skipped, 3u);
  EXPECT_EQ(o.done, 3u);
  EXPECT_EQ(query(db(), "SELECT count(*) FROM runs"), std::vector<std::string>{"6"});
  EXPECT_EQ(query(db(), "SELECT count(*) FROM experiments"), std::vector<std::string>{"1"});
  EXPECT_EQ(query(db(), kDeterministic), before);
  EXPECT_EQ(query(db(), "PRAGMA integrity_check"), std::vector<std::string>{"ok"});
  // Everything done: a resume runs nothing.
  EXPECT_EQ(run_batch(p, db(), resume).done, 0u);
  // Without --resume, a new experiment.
  run_batch(p, db(), {});
  EXPECT_EQ(query(db(), "SELECT count(*) FROM experiments"), std::vector<std::string>{"2"});
}

TEST_F(Batch, AFailedRunIsRecordedAndTheBatchGoesOn) {
  // A timeout no run can meet: each is recorded failed with the reason, none stops the rest.
  const BatchPlan p = load_batch_plan(plan("seeds: [1, 2, 3]\ntimeout: 1e-9\n"));
  const BatchOutcome o = run_batch(p, db(), {});
  EXPECT_EQ(o.failed, 3u);
  EXPECT_EQ(query(db(), "SELECT DISTINCT status FROM runs"), std::vector<std::string>{"failed"});
  EXPECT_EQ(query(db(), "SELECT count(*) FROM runs WHERE error LIKE 'timeout:%'"),
            std::vector<std::string>{"3"});
  EXPECT_EQ(query(db(), "SELECT count(*) FROM metrics"), std::vector<std::string>{"0"});
  // A resume retries them.
  BatchOptions resume;
  resume.resume = true;
  EXPECT_EQ(run_batch(p, db(), resume).failed, 3u);
}

TEST_F(Batch, AShardRunsItsRunsOnly) {
  const BatchPlan p = load_batch_plan(plan("seeds: { from: 1, count: 5 }\n"));
  BatchOptions s;
  s.shard = *parse_shard("1/2");
  const BatchOutcome o = run_batch(p, db(), s);
  EXPECT_EQ(o.selected, 2u);
  EXPECT_EQ(query(db(), "SELECT seed FROM runs ORDER BY seed"),
            (std::vector<std::string>{"2", "4"}));
}

TEST_F(Batch, MergingShardsGivesTheWholeBatchOnceWhateverTheOrderOrRepeats) {
  const BatchPlan p = load_batch_plan(
      plan("seeds: { from: 1, count: 4 }\nsweep: { families.Robot.limits.v_max: [0.3, 0.5] }\n"));
  run_batch(p, db(), {});  // the whole batch on one machine, for comparison
  std::vector<std::string> shards;
  for (int k = 0; k < 3; ++k) {
    BatchOptions o;
    o.shard = *parse_shard(std::to_string(k) + "/3");
    shards.push_back((dir_ / ("s" + std::to_string(k) + ".sqlite")).string());
    run_batch(p, shards.back(), o);
  }
  const std::string merged = (dir_ / "m.sqlite").string();
  {
    Database m(merged);
    for (const std::string& s : shards) EXPECT_GT(m.merge_from(s).added, 0u);
    // Again, and in another order: nothing more.
    for (auto it = shards.rbegin(); it != shards.rend(); ++it) {
      const Database::MergeCount c = m.merge_from(*it);
      EXPECT_EQ(c.added + c.replaced, 0u);
    }
  }
  EXPECT_EQ(query(merged, "SELECT count(*) FROM experiments"), std::vector<std::string>{"1"});
  EXPECT_EQ(query(merged, "SELECT count(*) FROM runs"), std::vector<std::string>{"8"});
  EXPECT_EQ(query(merged, kDeterministic), query(db(), kDeterministic));
  for (const char* table : {"poses", "events", "decisions", "agents"}) {
    const std::string q = std::string("SELECT count(*) FROM ") + table;
    EXPECT_EQ(query(merged, q), query(db(), q)) << table;
  }
  EXPECT_EQ(query(merged, "PRAGMA integrity_check"), std::vector<std::string>{"ok"});
}

TEST_F(Batch, MergeReplacesAnUnfinishedRunWithADoneOne) {
  const BatchPlan p = load_batch_plan(plan("seeds: [1, 2]\n"));
  run_batch(p, db(), {});
  const std::string crashed = (dir_ / "crashed.sqlite").string();
  run_batch(p, crashed, {});
  exec(crashed,
       "UPDATE runs SET status='running' WHERE seed=2; DELETE FROM metrics WHERE run_id=2;");
  Database m((dir_ / "m.sqlite").string());
  EXPECT_EQ(m.merge_from(crashed).added, 2u);
  const Database::MergeCount c = m.merge_from(db());
  EXPECT_EQ(c.replaced, 1u);
  EXPECT_EQ(c.kept, 1u);
  EXPECT_EQ(query((dir_ / "m.sqlite").string(), "SELECT seed, status FROM runs ORDER BY seed"),
            (std::vector<std::string>{"1|done", "2|done"}));
  // Not a robocoop database: refused, nothing changed.
  std::ofstream(dir_ / "junk.sqlite") << "not sqlite";
  EXPECT_THROW(m.merge_from((dir_ / "junk.sqlite").string()), DatabaseError);
}

TEST(Report, StudentQuantilesAndIntervalsOnKnownNumbers) {
  EXPECT_NEAR(t_quantile_975(1), 12.7062, 1e-4);
  EXPECT_NEAR(t_quantile_975(4), 2.7764, 1e-4);
  EXPECT_NEAR(t_quantile_975(30), 2.0423, 1e-4);
  EXPECT_NEAR(t_quantile_975(40), 2.0211, 2e-4);   // tables: 2.0211
  EXPECT_NEAR(t_quantile_975(120), 1.9799, 2e-4);  // 1.9799
  EXPECT_NEAR(t_quantile_975(100000), 1.95996, 1e-4);
  const std::vector<double> v = {1, 2, 3, 4, 5};
  const MetricSummary s = summarise_metric("m", v);
  EXPECT_EQ(s.n, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_NEAR(s.sd, std::sqrt(2.5), 1e-12);
  EXPECT_NEAR(s.ci95, 2.7764 * std::sqrt(2.5) / std::sqrt(5.0), 1e-4);
  const std::vector<double> one = {7};
  const MetricSummary o = summarise_metric("m", one);
  EXPECT_EQ(o.mean, 7.0);
  EXPECT_EQ(o.sd, 0.0);
  EXPECT_EQ(o.ci95, 0.0);
}

TEST_F(Batch, ReportSummarisesEachSweepPointOverItsSeeds) {
  const BatchPlan p = load_batch_plan(
      plan("seeds: [1, 2, 3]\nsweep: { families.Robot.limits.v_max: [0.3, 0.5] }\n"));
  run_batch(p, db(), {});
  exec(db(), "UPDATE runs SET status='failed' WHERE id = 6");  // one seed of the second point
  const std::vector<SweepPoint> points = summarise_database(db());
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].params, R"({"families.Robot.limits.v_max":0.3})");
  EXPECT_EQ(points[0].done, 3u);
  EXPECT_EQ(points[1].done, 2u);
  EXPECT_EQ(points[1].failed, 1u);
  ASSERT_FALSE(points[0].metrics.empty());
  EXPECT_EQ(points[0].metrics[0].name, "makespan_s");  // in DESIGN.md's order
  // The mean over the seeds is the mean of the stored values.
  const auto stored = query(db(),
                            "SELECT avg(m.value) FROM metrics m JOIN runs r ON r.id = m.run_id "
                            "WHERE m.name = 'path_length_m' AND r.id <= 3");
  const auto it = std::find_if(points[0].metrics.begin(), points[0].metrics.end(),
                               [](const MetricSummary& m) { return m.name == "path_length_m"; });
  ASSERT_NE(it, points[0].metrics.end());
  EXPECT_NEAR(it->mean, std::stod(stored[0]), 1e-9);
  EXPECT_EQ(it->n, 3u);
  // The slower robots take longer: the report shows it.
  EXPECT_GT(points[0].metrics[0].mean, points[1].metrics[0].mean);
  const std::string csv = report_csv(points);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "experiment,name,params,metric,n,mean,sd,ci95_low,ci95_high");
  EXPECT_NE(csv.find(R"(1,sweep,"{""families.Robot.limits.v_max"":0.3}",makespan_s,3,)"),
            std::string::npos)
      << csv;
  EXPECT_NE(report_table(points).find("1 not done"), std::string::npos);
}

TEST(SweepPlot, APanelPerMetricAPointPerValueALinePerOtherCombination) {
  // v swept over 3 numbers, w over 2, tracker over names (not plotted against).
  std::vector<SweepPoint> points;
  for (double v : {0.3, 0.4, 0.5})
    for (int w : {1, 2}) {
      SweepPoint p;
      p.experiment = 1;
      p.params = "{\"v\":" + std::to_string(v) + ",\"w\":" + std::to_string(w) +
                 ",\"tracker\":\"kanayama\"}";
      const std::vector<double> a = {v, v + 0.1}, b = {10.0 * w};
      p.metrics = {summarise_metric("makespan_s", a), summarise_metric("energy_j", b)};
      points.push_back(p);
    }
  EXPECT_EQ(swept_numeric_parameters(points), (std::vector<std::string>{"v", "w"}));
  const std::string svg = sweep_svg("t", points, "v");
  const auto count = [&](const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = svg.find(what); at != std::string::npos; at = svg.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("<g class=\"metric\""), 2u);
  EXPECT_EQ(count("<circle class=\"mean\""), 2u * 3u * 2u);  // metrics x values x series
  EXPECT_EQ(count("<polyline"), 2u * 2u);
  EXPECT_NE(svg.find("tracker = \"kanayama\", w = 1"), std::string::npos)
      << svg.substr(svg.size() - 400);
  EXPECT_NE(svg.find("v = 0.4: 0.45 +- "), std::string::npos);  // mean of 0.4 and 0.5, with its CI
}

}  // namespace
}  // namespace robocoop::experiments
