// End to end: `robocoop generate` as a user types it, and the safety layer in whole runs — blind
// robots driven at each other, planner failures injected into half the solves, a slice of the
// generated suite — with what lands in the database (docs/safety.md, docs/suite.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "../scratch_folder.hpp"
#include "../sqlite_rows.hpp"
#include "process_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using process_support::Process;

const std::string kSource = ROBOCOOP_SOURCE_DIR;

class SafetyCli : public robocoop::test_support::ScratchFolderTest {
 protected:
  SafetyCli() : ScratchFolderTest("robocoop-safety-cli") {}

  // Runs robocoop to the end; its status, and its output in `log`.
  int robocoop(const std::vector<std::string>& args, std::string* log = nullptr) const {
    Process p(args, path("log.txt"));
    const std::optional<int> status = p.wait(240s);
    if (log) *log = process_support::read_file(path("log.txt"));
    return status.value_or(-1);
  }
  std::vector<std::string> rows(const fs::path& db, const std::string& sql) const {
    return robocoop::test_support::sqlite_rows(db.string(), sql);
  }
  double metric(const fs::path& db, const std::string& name) const {
    const auto r = rows(db, "SELECT value FROM metrics WHERE name='" + name + "'");
    return r.empty() ? -1.0 : std::stod(r[0]);
  }
};

TEST_F(SafetyCli, GenerateWritesScenariosThatCheckAndRun) {
  std::string log;
  ASSERT_EQ(robocoop({"generate", "corridor", "--count", "3", "--seed", "40", path("gen").string()},
                     &log),
            0)
      << log;
  const std::string listed = log;
  for (int seed = 40; seed <= 42; ++seed) {
    const fs::path f = path("gen") / ("corridor-" + std::to_string(seed) + ".yaml");
    ASSERT_TRUE(fs::is_regular_file(f)) << f;
    EXPECT_THAT(listed, ::testing::HasSubstr(f.string() + "  (lower bound "));
    ASSERT_EQ(robocoop({"check", f.string()}, &log), 0) << log;
    EXPECT_THAT(log, ::testing::HasSubstr("ok (scenario 'corridor-" + std::to_string(seed) + "'"));
  }
  // Again, elsewhere: the same bytes.
  ASSERT_EQ(
      robocoop({"generate", "corridor", "--count", "1", "--seed", "41", path("again").string()}),
      0);
  EXPECT_EQ(process_support::read_file(path("again") / "corridor-41.yaml"),
            process_support::read_file(path("gen") / "corridor-41.yaml"));
  // And it runs, with its lower bound among the metrics.
  ASSERT_EQ(robocoop({"run", (path("gen") / "corridor-40.yaml").string(), "--set", "duration=3",
                      "--db", path("r.sqlite").string(), "--quiet"},
                     &log),
            0)
      << log;
  EXPECT_GT(metric(path("r.sqlite"), "makespan_lower_bound_s"), 0.0);
}

TEST_F(SafetyCli, GenerateRefusesWhatItCannotDoAndWritesNothing) {
  std::string log;
  EXPECT_EQ(robocoop({"generate", "maze", path("gen").string()}, &log), 2);
  EXPECT_THAT(log, ::testing::HasSubstr("unknown scenario family 'maze'"));
  EXPECT_FALSE(fs::exists(path("gen")));
  write("file", "x");
  EXPECT_EQ(robocoop({"generate", "swap", path("file").string()}, &log), 2);
  EXPECT_EQ(robocoop({"generate", "swap", "--count", "0", path("gen").string()}, &log), 2);
  EXPECT_FALSE(fs::exists(path("gen")));
}

// Two robots whose planner avoids nothing, driven at each other (the crash of
// Cli.CollisionsAreRecordedAndTheRunGoesOn, with the default safety layer): they stop short.
TEST_F(SafetyCli, TheSafetyLayerStopsBlindRobotsShortOfEachOther) {
  const fs::path sc = write("blind.yaml", R"yaml(
robocoop: 1
name: blind
duration: 20
families:
  Blind: { planner: { method: reactive, k_obstacle: 0, k_robot: 0 }, limits: { v_max: 0.8 } }
world:
  obstacles:
    - { id: P, circle: { center: [2, 3], radius: 0.3 } }
agents:
  - { id: A, family: Blind, pose: [0, 0, 0], goal: [4, 0] }
  - { id: B, family: Blind, pose: [4, 0, 3.14159], goal: [0, 0] }
  - { id: C, family: Blind, pose: [0, 3, 0], goal: [4, 3] }
)yaml");
  std::string log;
  ASSERT_EQ(robocoop({"run", sc.string(), "--quiet", "--db", path("r.sqlite").string()}, &log), 0)
      << log;
  const fs::path db = path("r.sqlite");
  EXPECT_EQ(metric(db, "collisions_robot"), 0.0);
  EXPECT_EQ(metric(db, "collisions_obstacle"), 0.0);
  EXPECT_GT(metric(db, "min_separation_m"), 0.4);  // the two radii
  EXPECT_GT(metric(db, "safety_interventions"), 10.0);
  // C, whose planner does not see the post on its way either, stops short of it.
  EXPECT_GT(metric(db, "min_clearance_m"), 0.0);
}

// Half of every solve fails (an injected fault): the robots fall back, each failure is an
// event, and nothing collides.
TEST_F(SafetyCli, HalfTheSolvesFailingCollidesNothing) {
  std::string log;
  ASSERT_EQ(
      robocoop({"generate", "swap", "--count", "1", "--seed", "3", path("gen").string()}, &log), 0)
      << log;
  const fs::path sc = path("gen") / "swap-3.yaml";
  ASSERT_EQ(
      robocoop({"run", sc.string(), "--quiet", "--db", path("r.sqlite").string(), "--set",
                "disturbances=[{ kind: planner_failure, share: 0.5 }]", "--set", "duration=40"},
               &log),
      0)
      << log;
  const fs::path db = path("r.sqlite");
  // Half of the solves fail; planner_failures counts the plans that fell back, and a planned
  // step tries a second solve when its first fails, so they are fewer than half the solves.
  const double solves = metric(db, "planner_solves"), failures = metric(db, "planner_failures");
  ASSERT_GT(solves, 200.0);
  EXPECT_GT(failures / solves, 0.25);
  EXPECT_LT(failures / solves, 0.5);
  EXPECT_EQ(metric(db, "collisions_robot"), 0.0);
  EXPECT_EQ(metric(db, "collisions_obstacle"), 0.0);
  EXPECT_GT(
      std::stoi(rows(
          db,
          "SELECT count(*) FROM events WHERE kind='planner_fallback' AND detail LIKE '%injected%'")
                    [0]),
      50);
  // A fault needs its share; a bias takes none.
  const fs::path bad = write("bad.yaml",
                             "robocoop: 1\nname: x\nfamilies: { R: {} }\nagents:\n"
                             "  - { id: A, family: R, pose: [0, 0], goal: [1, 0] }\n"
                             "disturbances:\n  - { kind: planner_failure }\n"
                             "  - { agent: A, share: 0.5 }\n");
  EXPECT_EQ(robocoop({"check", bad.string()}, &log), 2);
  EXPECT_THAT(log, ::testing::HasSubstr(bad.string() + ":7:5: error:"));
  EXPECT_THAT(log, ::testing::HasSubstr("missing 'disturbances.0.share'"));
  EXPECT_THAT(log, ::testing::HasSubstr(bad.string() + ":8:"));
}

// A CI-sized slice of the generated suite, default settings, also with a lossy and late radio
// and with half the solves failing: not one collision, in any run. (At most 40 simulated
// seconds a run: what is asked here is safety, not arrival.)
TEST_F(SafetyCli, ASliceOfTheSuiteHasNoCollisionEvenWithALossyRadioAndFailingSolves) {
  const std::string generate = R"yaml(robocoop-batch: 1
name: ci-slice
generate:
  - { family: cross, count: 5, seed: 1 }
  - { family: swap, count: 3, seed: 51 }
  - { family: pass, count: 5, seed: 101 }
  - { family: corridor, count: 4, seed: 151 }
  - { family: clutter, count: 3, seed: 201 }
  - { family: formation, count: 3, seed: 251 }
  - { family: landmark, count: 2, seed: 276 }
record: { every: 1.0, poses: false }
sweep:
  duration: [40]
)yaml";
  const std::string variants[] = {"", "  radio: [{ loss: 0.2, latency: 0.2 }]\n",
                                  "  disturbances: [[{ kind: planner_failure, share: 0.5 }]]\n"};
  for (std::size_t k = 0; k < std::size(variants); ++k) {
    const fs::path p = write("slice-" + std::to_string(k) + ".yaml", generate + variants[k]);
    const fs::path db = path("slice-" + std::to_string(k) + ".sqlite");
    std::string log;
    ASSERT_EQ(robocoop({"batch", p.string(), "--db", db.string(), "-j", "2", "--quiet"}, &log), 0)
        << log;
    EXPECT_EQ(rows(db, "SELECT count(*) FROM runs WHERE status='done'"),
              std::vector<std::string>{"25"})
        << variants[k];
    EXPECT_EQ(rows(db,
                   "SELECT r.scenario FROM runs r JOIN metrics m ON m.run_id=r.id WHERE m.name IN "
                   "('collisions_robot', 'collisions_obstacle') AND m.value > 0"),
              std::vector<std::string>{})
        << variants[k];
  }
}

}  // namespace
