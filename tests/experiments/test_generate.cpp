// Generated scenarios (docs/suite.md): every family's files load as any user's would, hold only
// what a user writes first, draw over the stated ranges, keep starts and goals clear, and are a
// function of (family, seed) alone; a `generate:` plan runs them and the report sums them up by
// family.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "../scratch_folder.hpp"
#include "../sqlite_rows.hpp"
#include "robocoop/environment/obstacle_map.hpp"
#include "robocoop/experiments/batch.hpp"
#include "robocoop/experiments/generate.hpp"
#include "robocoop/experiments/runner.hpp"
#include "robocoop/experiments/scenario.hpp"
#include "robocoop/experiments/suite_report.hpp"
#include "robocoop/experiments/summary.hpp"

namespace robocoop::experiments {
namespace {

namespace fs = std::filesystem;

Scenario load(const GeneratedScenario& g) {
  return load_scenario_text(g.yaml, g.name + ".yaml");
}

TEST(Generate, EveryFamilyLoadsWithoutAWarningOverManySeeds) {
  for (std::string_view family : generated_families())
    for (std::uint64_t seed = 1; seed <= 40; ++seed) {
      const GeneratedScenario g = generate_scenario(family, seed);
      EXPECT_EQ(g.name, std::string(family) + "-" + std::to_string(seed));
      Scenario sc;
      ASSERT_NO_THROW(sc = load(g)) << g.yaml;
      EXPECT_TRUE(sc.warnings.empty()) << g.yaml;
      EXPECT_EQ(sc.seed, seed);
      ASSERT_EQ(sc.families.size(), 1u);
    }
}

TEST(Generate, TheSameFamilyAndSeedAreTheSameFileAndOtherSeedsAreNot) {
  for (std::string_view family : generated_families()) {
    EXPECT_EQ(generate_scenario(family, 5).yaml, generate_scenario(family, 5).yaml);
    EXPECT_NE(generate_scenario(family, 5).yaml, generate_scenario(family, 6).yaml);
  }
  EXPECT_THROW(generate_scenario("nope", 1), std::invalid_argument);
}

// Only what a user writes first: the robot's radius and two limits, poses and goals (leaders
// and offsets, a landmark with its localisation and sensor noise, where the family is about
// them); every other setting at its default.
TEST(Generate, TheFilesHoldOnlyWhatAUserWritesFirst) {
  const std::set<std::string> allowed_family_keys = {"radius", "limits", "sensors", "localisation"};
  for (std::string_view family : generated_families())
    for (std::uint64_t seed = 1; seed <= 10; ++seed) {
      const GeneratedScenario g = generate_scenario(family, seed);
      const std::set<std::string> top = {"robocoop", "name",     "seed",  "duration",
                                         "world",    "families", "agents"};
      std::istringstream in(g.yaml);
      std::string line;
      bool in_family = false;
      while (std::getline(in, line)) {
        if (line.empty() || line[0] == '#') continue;
        if (line[0] != ' ') {
          const std::string key = line.substr(0, line.find(':'));
          EXPECT_TRUE(top.count(key)) << key << " in\n" << g.yaml;
          in_family = key == "families";
          continue;
        }
        if (in_family && line.rfind("    ", 0) == 0 && line[4] != ' ') {
          const std::string key = line.substr(4, line.find(':') - 4);
          EXPECT_TRUE(allowed_family_keys.count(key)) << key << " in\n" << g.yaml;
          if (key == "sensors" || key == "localisation") {
            EXPECT_EQ(family, "landmark");
          }
        }
      }
    }
}

TEST(Generate, RobotsAreDrawnOverTheStatedRangesWithClearStartsAndGoals) {
  std::map<std::string, std::pair<std::size_t, std::size_t>> robots;  // family -> min, max count
  for (std::string_view family : generated_families())
    for (std::uint64_t seed = 1; seed <= 60; ++seed) {
      const GeneratedScenario g = generate_scenario(family, seed);
      const Scenario sc = load(g);
      const agents::RobotConfig& r = sc.families[0].robot;
      EXPECT_GE(r.radius, 0.15);
      EXPECT_LE(r.radius, 0.4);
      EXPECT_GE(r.limits.v_max, 0.3);
      EXPECT_LE(r.limits.v_max, 1.0);
      EXPECT_GE(r.limits.w_max, 0.8);
      EXPECT_LE(r.limits.w_max, 3.0);
      auto& [lo, hi] = robots.try_emplace(std::string(family), 1000, 0).first->second;
      lo = std::min(lo, sc.agents.size());
      hi = std::max(hi, sc.agents.size());
      const environment::ObstacleMap map(sc.world.bounds, sc.world.obstacles);
      double lb = 0.0;
      for (std::size_t i = 0; i < sc.agents.size(); ++i) {
        const AgentSpec& a = sc.agents[i];
        EXPECT_GE(map.nearest({a.pose.x, a.pose.y}).distance, r.radius + 0.2)
            << g.name << " " << a.id;
        if (a.goal) {
          EXPECT_GE(map.nearest(*a.goal).distance, r.radius + 0.2) << g.name << " " << a.id;
          lb =
              std::max(lb, (*a.goal - Eigen::Vector2d(a.pose.x, a.pose.y)).norm() / r.limits.v_max);
        }
        for (std::size_t j = i + 1; j < sc.agents.size(); ++j) {
          const AgentSpec& b = sc.agents[j];
          EXPECT_GE(std::hypot(a.pose.x - b.pose.x, a.pose.y - b.pose.y), 2.0 * r.radius + 0.3)
              << g.name;
          if (a.goal && b.goal) {
            EXPECT_GE((*a.goal - *b.goal).norm(), 4.0 * r.radius - 1e-3) << g.name;
          }
        }
      }
      // The lower bound of the header, and the run's duration: 3 x that + 60 s.
      EXPECT_NEAR(g.lower_bound_s, lb, 1e-3 * lb + 1e-3) << g.name;
      EXPECT_NEAR(sc.duration, std::ceil(3.0 * g.lower_bound_s + 60.0), 1.0) << g.name;
    }
  // The counts of the issue: cross 2-6, swap 4-32, clutter 8-20, formation a leader and 2-4,
  // landmark one robot; seeds 1-60 reach near both ends.
  EXPECT_EQ(robots["cross"].first, 2u);
  EXPECT_EQ(robots["cross"].second, 6u);
  EXPECT_LE(robots["swap"].first, 6u);
  EXPECT_GE(robots["swap"].second, 28u);
  EXPECT_LE(robots["clutter"].first, 10u);
  EXPECT_GE(robots["clutter"].second, 18u);
  EXPECT_EQ(robots["formation"].first, 3u);
  EXPECT_EQ(robots["formation"].second, 5u);
  EXPECT_EQ(robots["landmark"].first, 1u);
  EXPECT_EQ(robots["landmark"].second, 1u);
}

TEST(Generate, EachFamilyIsWhatItsNameSays) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    // swap: every goal the antipode of its start about the centre.
    const Scenario swap = load(generate_scenario("swap", seed));
    for (const AgentSpec& a : swap.agents)
      EXPECT_NEAR((*a.goal + Eigen::Vector2d(a.pose.x, a.pose.y)).norm(), 0.0, 1e-3);
    // corridor: a wall across at x = 0 with one gap, every robot to the other side.
    const Scenario corridor = load(generate_scenario("corridor", seed));
    ASSERT_EQ(corridor.world.obstacles.size(), 2u);
    for (const AgentSpec& a : corridor.agents) EXPECT_LT(a.pose.x * a.goal->x(), 0.0);
    // formation: followers with a leader and no goal.
    const Scenario formation = load(generate_scenario("formation", seed));
    for (std::size_t i = 1; i < formation.agents.size(); ++i) {
      EXPECT_EQ(formation.agents[i].leader, std::optional<std::size_t>(0));
      EXPECT_FALSE(formation.agents[i].goal);
    }
    // landmark: mono-landmark localisation on a landmark 2-15 m from the start.
    const Scenario landmark = load(generate_scenario("landmark", seed));
    ASSERT_EQ(landmark.world.landmarks.size(), 1u);
    const double d = landmark.world.landmarks[0].position.head<2>().norm();
    EXPECT_GE(d, 2.0 - 1e-3);
    EXPECT_LE(d, 15.0 + 1e-3);
    EXPECT_EQ(landmark.families[0].robot.localisation, agents::LocalisationMethod::mono_landmark);
    // clutter: obstacles over 5-15 % of the area (they may overlap a little: the sum is an
    // upper bound on the cover).
    const Scenario clutter = load(generate_scenario("clutter", seed));
    EXPECT_GE(clutter.agents.size(), 8u);
    EXPECT_GT(clutter.world.obstacles.size(), 2u);
  }
}

TEST(Generate, ReferencesNameAFamilyAndASeed) {
  EXPECT_EQ(generated_reference("cross", 17), "generate:cross:17");
  const auto r = parse_generated_reference("generate:swap:42");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->family, "swap");
  EXPECT_EQ(r->seed, 42u);
  EXPECT_FALSE(parse_generated_reference("generate:nope:1"));
  EXPECT_FALSE(parse_generated_reference("generate:swap:"));
  EXPECT_FALSE(parse_generated_reference("generate:swap:1x"));
  EXPECT_FALSE(parse_generated_reference("swap-1.yaml"));
}

// Every run with a goal has its straight-line lower bound as a metric.
TEST(Generate, EveryRunRecordsItsMakespanLowerBound) {
  const GeneratedScenario g = generate_scenario("pass", 3);
  Scenario sc = load(g);
  sc.duration = 2.0;
  const RunResult r = run_scenario(sc);
  ASSERT_TRUE(r.metric("makespan_lower_bound_s"));
  EXPECT_NEAR(*r.metric("makespan_lower_bound_s"), g.lower_bound_s, 1e-3 * g.lower_bound_s);
}

class SuitePlan : public test_support::ScratchFolderTest {
 protected:
  SuitePlan() : ScratchFolderTest("robocoop-suite") {}
  std::string plan(const std::string& body) const {
    const fs::path p = dir_ / "plan.yaml";
    std::ofstream(p) << "robocoop-batch: 1\nname: mini-suite\n" << body;
    return p.string();
  }
  std::vector<Diagnostic> errors(const std::string& body) const {
    try {
      load_batch_plan(plan(body));
    } catch (const InputError& e) {
      return e.diagnostics();
    }
    ADD_FAILURE() << "the plan loaded:\n" << body;
    return {};
  }
};

TEST_F(SuitePlan, AGenerateEntryMakesOneRunPerScenarioWithItsOwnSeed) {
  const BatchPlan p =
      load_batch_plan(plan("generate:\n  - { family: cross, count: 3, seed: 10 }\n"
                           "  - { family: pass, count: 2, seed: 20 }\n"));
  ASSERT_EQ(p.runs.size(), 5u);
  EXPECT_TRUE(p.scenario_file.empty());
  EXPECT_EQ(p.runs[0].seed, 10u);
  EXPECT_EQ(p.runs[2].seed, 12u);
  EXPECT_EQ(p.runs[3].generated->family, "pass");
  EXPECT_EQ(p.runs[4].seed, 21u);
  EXPECT_EQ(p.runs[0].params_json, R"({"scenario":"cross-10"})");
  // With seeds and a sweep: scenarios slowest, then the sweep, then the seeds.
  const BatchPlan q =
      load_batch_plan(plan("generate:\n  - { family: swap, count: 2, seed: 1 }\n"
                           "seeds: [7, 8]\nsweep:\n  radio.loss: [0.0, 0.2]\n"));
  ASSERT_EQ(q.runs.size(), 8u);
  EXPECT_EQ(nlohmann::json::parse(q.runs[1].params_json),
            nlohmann::json::parse(R"({"scenario":"swap-1","radio.loss":0.0})"));
  EXPECT_EQ(q.runs[1].seed, 8u);
  EXPECT_EQ(nlohmann::json::parse(q.runs[2].params_json),
            nlohmann::json::parse(R"({"scenario":"swap-1","radio.loss":0.2})"));
  EXPECT_EQ(q.runs[4].generated->seed, 2u);
}

TEST_F(SuitePlan, ItsMistakesAreLocatedInThePlan) {
  auto e = errors("generate:\n  - { family: nope, count: 3 }\n");
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e[0].where.line, 4);
  EXPECT_NE(e[0].message.find("must be one of"), std::string::npos) << e[0].message;
  e = errors("scenario: x.yaml\ngenerate:\n  - { family: cross }\n");
  ASSERT_FALSE(e.empty());
  EXPECT_NE(e[0].message.find("either 'scenario' or 'generate'"), std::string::npos)
      << e[0].message;
  e = errors("generate:\n  - { count: 3 }\n");
  ASSERT_FALSE(e.empty());
  EXPECT_NE(e[0].message.find("'family' is required"), std::string::npos) << e[0].message;
  // A sweep value the generated scenarios refuse, located where the plan gives it.
  e = errors("generate:\n  - { family: cross, count: 2 }\nsweep:\n  radio.loss: [0.1, 2.0]\n");
  ASSERT_FALSE(e.empty());
  EXPECT_EQ(e[0].where.line, 6);
  EXPECT_NE(e[0].message.find("cross-1"), std::string::npos) << e[0].message;
}

TEST_F(SuitePlan, ABatchWritesItsScenariosBesideTheDatabaseAndTheReportSumsThemUpByFamily) {
  const BatchPlan p = load_batch_plan(plan("generate:\n  - { family: pass, count: 2, seed: 3 }\n"
                                           "  - { family: landmark, count: 1, seed: 9 }\n"
                                           "sweep: { duration: [6], families.Robot.safety.method: [barrier, none] }\n"
                                           "record: { every: 1.0, poses: false }\n"));
  const std::string db = (dir_ / "out" / "suite.sqlite").string();
  BatchOptions options;
  options.jobs = 2;
  const BatchOutcome o = run_batch(p, db, options);
  EXPECT_EQ(o.done, 6u);
  // runs.scenario names the file written, which is the generated text.
  const auto scenarios = test_support::sqlite_rows(db, "SELECT scenario FROM runs ORDER BY id");
  ASSERT_EQ(scenarios.size(), 6u);
  EXPECT_EQ(fs::path(scenarios[0]), dir_ / "out" / "scenarios" / "pass-3.yaml");
  std::ifstream in(scenarios[4]);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), generate_scenario("landmark", 9).yaml);
  // One table per sweep point (the scenario aside), a row per family and the total.
  const std::vector<SuiteTable> t = summarise_suite(db);
  ASSERT_EQ(t.size(), 2u);
  ASSERT_EQ(t[0].families.size(), 3u);
  EXPECT_EQ(t[0].families[0].family, "pass");
  EXPECT_EQ(t[0].families[0].runs, 2u);
  EXPECT_EQ(t[0].families[1].family, "landmark");
  EXPECT_EQ(t[0].families[2].family, "all");
  EXPECT_EQ(t[0].families[2].runs, 3u);
  EXPECT_EQ(t[0].families[2].filtered_runs, 3u);
  EXPECT_EQ(t[1].families[2].filtered_runs, 0u);  // safety: none has no interventions metric
  const std::string table = suite_table(t);
  EXPECT_NE(table.find("pass"), std::string::npos) << table;
  EXPECT_NE(table.find("makespan / LB"), std::string::npos) << table;
  EXPECT_NE(table.find(R"("families.Robot.safety.method":"none")"), std::string::npos) << table;
}

// What a run's table shows: a mean keeps the fraction it has, a single value is as it is.
TEST(Summary, MeansOfCountsKeepTheirFraction) {
  EXPECT_EQ(format_metric_mean("goals_reached", 1.5), "1.50");
  EXPECT_EQ(format_metric_mean("goals_reached", 2.0), "2");
  EXPECT_EQ(format_metric_value("goals_reached", 2.0), "2");
  EXPECT_EQ(format_metric_mean("makespan_s", 12.25), "12.250");
}

}  // namespace
}  // namespace robocoop::experiments
