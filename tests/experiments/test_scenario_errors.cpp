// Configuration errors in scenario files (DESIGN.md §6, §9): every class of mistake is reported
// as FILE:LINE:COL (1-based) with a message that says what is wrong.
#include <gtest/gtest.h>

#include <set>
#include <string>
#include <vector>

#include "robocoop/experiments/scenario.hpp"
#include "scenario_test_support.hpp"

namespace robocoop::experiments {
namespace {

using scenario_test::column_of;
using scenario_test::errors_of;
using scenario_test::file_errors_of;
using scenario_test::first_is;
using scenario_test::TempScenario;

// --- YAML and the top level ---------------------------------------------------------------------

TEST(ScenarioErrors, YamlSyntaxErrorIsLocated) {
  const std::string yaml = R"(robocoop: 1
name: t: u
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 2, 8, "YAML syntax"));
}

TEST(ScenarioErrors, YamlSyntaxErrorInAFileNamesTheFile) {
  const TempScenario f("indent.yaml", R"(robocoop: 1
name: t
  bad: x
)");
  const auto d = file_errors_of(f.path());
  EXPECT_TRUE(first_is(d, f.path(), 3, 6, "YAML syntax"));
}

TEST(ScenarioErrors, UnreadableFile) {
  const std::string path = "/nonexistent-robocoop-dir/none.yaml";
  const auto d = file_errors_of(path);
  EXPECT_TRUE(first_is(d, path, 1, 1, "cannot read"));
}

TEST(ScenarioErrors, TopLevelNotAMapping) {
  EXPECT_TRUE(first_is(errors_of("- robocoop\n- 1\n"), "bad.yaml", 1, 1, "YAML mapping"));
  EXPECT_TRUE(first_is(errors_of("just text\n"), "bad.yaml", 1, 1, "YAML mapping"));
  EXPECT_TRUE(first_is(errors_of(""), "bad.yaml", 1, 1, "YAML mapping"));
}

TEST(ScenarioErrors, MissingVersion) {
  const std::string yaml = R"(name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 1, 1, "missing 'robocoop'"));
}

TEST(ScenarioErrors, WrongVersion) {
  const std::string yaml = R"(robocoop: 2
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 1, 11, "unsupported scenario format version 2"));
}

TEST(ScenarioErrors, MissingName) {
  const std::string yaml = R"(robocoop: 1
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 1, 1, "missing 'name'"));
}

TEST(ScenarioErrors, MissingFamilies) {
  const std::string yaml = R"(robocoop: 1
name: t
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  EXPECT_TRUE(first_is(errors_of(yaml), "bad.yaml", 1, 1, "missing 'families'"));
}

TEST(ScenarioErrors, EmptyFamilies) {
  const std::string yaml = R"(robocoop: 1
name: t
families: {}
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  EXPECT_TRUE(first_is(errors_of(yaml), "bad.yaml", 3, 11, "'families' must be a mapping"));
}

TEST(ScenarioErrors, MissingAgents) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 1, 1, "missing 'agents'"));
}

TEST(ScenarioErrors, EmptyAgentsList) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents: []
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, 9, "'agents' must list at least one robot"));
}

// --- unknown and duplicate keys -----------------------------------------------------------------

TEST(ScenarioErrors, UnknownTopLevelKeyWithSuggestion) {
  const std::string yaml = R"(robocoop: 1
name: t
seeed: 3
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 3, 1, "unknown setting 'seeed' (did you mean 'seed'?)"));
}

TEST(ScenarioErrors, UnknownFamilyKeyWithSuggestion) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radiu: 0.3 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 4, 12,
                       "unknown setting 'families.Robot.radiu' (did you mean 'radius'?)"));
}

TEST(ScenarioErrors, UnknownLimitsKeyWithSuggestion) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot:
    limits:
      v_max: 0.5
      wmax: 1.0
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 7, 7,
                       "unknown setting 'families.Robot.limits.wmax' (did you mean 'w_max'?)"));
}

TEST(ScenarioErrors, UnknownAgentKeyWithSuggestion) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], gaol: [5, 5] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, column_of(yaml, 6, "gaol"),
                       "unknown setting 'agents.R1.gaol' (did you mean 'goal'?)"));
}

TEST(ScenarioErrors, UnknownAgentKeyFarFromAnyHasNoSuggestion) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], colour: red }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, column_of(yaml, 6, "colour"),
                       "unknown setting 'agents.R1.colour'"));
  EXPECT_EQ(d[0].message.find("did you mean"), std::string::npos) << d[0].message;
}

TEST(ScenarioErrors, DuplicateKeyInAFamily) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot:
    radius: 0.2
    radius: 0.3
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, 5, "duplicate key 'radius'"));
}

TEST(ScenarioErrors, DuplicateKeyAtTopLevel) {
  const std::string yaml = R"(robocoop: 1
name: a
name: b
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  EXPECT_TRUE(first_is(errors_of(yaml), "bad.yaml", 3, 1, "duplicate key 'name'"));
}

// --- types and values ---------------------------------------------------------------------------

TEST(ScenarioErrors, TextWhereANumberIsExpected) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: big }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 4, 20, "'families.Robot.radius' must be a number"));
  EXPECT_NE(d[0].message.find("'big'"), std::string::npos) << d[0].message;
}

TEST(ScenarioErrors, TextWhereAWholeNumberIsExpected) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { group: G, family: Robot, count: 2.5, layout: grid }
)";
  EXPECT_TRUE(first_is(errors_of(yaml), "bad.yaml", 6, column_of(yaml, 6, "2.5"),
                       "'agents.G.count' must be a whole number"));
}

TEST(ScenarioErrors, ListWhereAMappingIsExpected) {
  const std::string yaml = R"(robocoop: 1
name: t
timing: [0.01, 0.02]
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 3, 9, "expected a mapping of settings for 'timing'"));
  EXPECT_NE(d[0].message.find("a list"), std::string::npos) << d[0].message;
}

// A required setting below a section given as a list: the one mistake is reported once, where it
// is, not again as missing settings located at the top of the file.
TEST(ScenarioErrors, ListWhereAMappingIsExpectedReportsOnlyTheMistake) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: O1, circle: [5, 5, 1] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, column_of(yaml, 5, "[5"),
                       "expected a mapping of settings for 'world.obstacles.O1.circle'"));
  EXPECT_EQ(d.size(), 1u) << scenario_test::describe(d);
}

// Same for a list item that is not a mapping.
TEST(ScenarioErrors, AgentThatIsNotAMappingReportsOnlyTheMistake) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
  - 5
)";
  const auto d = errors_of(yaml);
  EXPECT_TRUE(first_is(d, "bad.yaml", 7, 5, "expected a mapping of settings for 'agents.1'"));
  EXPECT_EQ(d.size(), 1u) << scenario_test::describe(d);
}

TEST(ScenarioErrors, MappingWhereAListIsExpected) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles: { id: O1 }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 4, 14, "'world.obstacles' must be a list, got a mapping"));
}

TEST(ScenarioErrors, MappingWherePoseListIsExpected) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: { x: 0, y: 0 } }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, column_of(yaml, 6, "{ x"),
                       "'agents.R1.pose' must be a list of 2 or 3 numbers, got a mapping"));
}

// `agents:` as a mapping is one mistake; it should not also be called an empty list.
TEST(ScenarioErrors, AgentsAsAMappingIsReportedOnce) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents: { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, 9, "'agents' must be a list, got a mapping"));
  EXPECT_EQ(d.size(), 1u) << scenario_test::describe(d);
}

TEST(ScenarioErrors, NotANumber) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: .nan }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 4, 20, "'families.Robot.radius' must be a finite number"));
}

TEST(ScenarioErrors, InfiniteNumber) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot:
    limits: { v_max: .inf }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, 22,
                       "'families.Robot.limits.v_max' must be a finite number, got '.inf'"));
}

TEST(ScenarioErrors, InfiniteCoordinateInAPose) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [-.inf, 0, 0] }
)";
  EXPECT_TRUE(first_is(errors_of(yaml), "bad.yaml", 6, column_of(yaml, 6, "-.inf"),
                       "'agents.R1.pose[0]' must be a finite number"));
}

TEST(ScenarioErrors, ZeroRadius) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 4, 20, "'families.Robot.radius' must be > 0, got 0"));
}

TEST(ScenarioErrors, NegativeSpeedLimit) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot:
    limits: { v_max: -0.5 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  EXPECT_TRUE(first_is(errors_of(yaml), "bad.yaml", 5, 22,
                       "'families.Robot.limits.v_max' must be > 0, got -0.5"));
}

TEST(ScenarioErrors, ZeroPhysicsStep) {
  const std::string yaml = R"(robocoop: 1
name: t
timing: { physics_dt: 0 }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 3, 23, "'timing.physics_dt' must be > 0"));
}

TEST(ScenarioErrors, ZeroBeams) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot:
    sensors:
      range: { beams: 0 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, 23,
                       "'families.Robot.sensors.range.beams' must be in [1, 4096], got 0"));
}

TEST(ScenarioErrors, RadioLossAboveOne) {
  const std::string yaml = R"(robocoop: 1
name: t
radio: { range: 10, loss: 1.5 }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 3, 27, "'radio.loss' must be in [0, 1], got 1.5"));
}

// --- choices ------------------------------------------------------------------------------------

TEST(ScenarioErrors, CarLikeKeysOnAUnicycleFamily) {
  // wheelbase and limits.steer_max belong to a car-like family: on a unicycle each is an error
  // where it is written (not an unknown key: the message says whom it is for).
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot:
    wheelbase: 0.4
    limits: { v_max: 0.5, steer_max: 0.5 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 2u) << scenario_test::describe(d);
  EXPECT_TRUE(
      first_is(d, "bad.yaml", 5, 16,
               "'families.Robot.wheelbase' applies only to a car-like family (model: car-like)"));
  EXPECT_TRUE(scenario_test::is_diagnostic(
      d, 1, "bad.yaml", 6, 38,
      "'families.Robot.limits.steer_max' applies only to a car-like family"));
}

TEST(ScenarioErrors, CarLikeKeysOutOfRange) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot:
    model: car-like
    wheelbase: 0
    limits: { steer_max: 1.6 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 2u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, 16, "'families.Robot.wheelbase' must be > 0, got 0"));
  EXPECT_TRUE(scenario_test::is_diagnostic(
      d, 1, "bad.yaml", 7, 26,
      "'families.Robot.limits.steer_max' must be in (0, 1.570796327), got 1.6"));
  // Negative and zero steering limits too; pi/2 itself (a wheel across the car) is out.
  for (const char* bad : {"-0.1", "0", "1.5707963267948966"}) {
    const std::string y = R"(robocoop: 1
name: t
families:
  Robot: { model: car-like, limits: { steer_max: )" +
                          std::string(bad) + R"( } }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
    const auto e = errors_of(y);
    ASSERT_EQ(e.size(), 1u) << bad << scenario_test::describe(e);
    EXPECT_EQ(e[0].where.line, 4) << bad;
  }
}

TEST(ScenarioErrors, WheelsOnACarLikeFamily) {
  // A car has no differential drive: its wheel settings would mean nothing.
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot:
    model: car-like
    wheels: { base: 0.3 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(
      first_is(d, "bad.yaml", 6, 13,
               "'families.Robot.wheels' applies only to a unicycle (a differential drive)"));
}

TEST(ScenarioErrors, CarLikeNeedsTheFlatnessPlannerAndNoLeader) {
  // The reactive baseline's reference (and a follower's pursuit, which uses it) turns in
  // place: not for a car.
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { model: car-like, planner: { method: reactive } }
  Car: { model: car-like }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
  - { id: C1, family: Car, pose: [3, 0, 0], goal: [6, 0] }
  - { id: C2, family: Car, pose: [3, 2, 0], leader: C1 }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 2u) << scenario_test::describe(d);
  EXPECT_TRUE(
      first_is(d, "bad.yaml", 4, 48,
               "'families.Robot.planner.method': a car-like family plans with flatness-bspline"));
  EXPECT_TRUE(scenario_test::is_diagnostic(d, 1, "bad.yaml", 9, 53,
                                           "a car-like robot cannot be a follower"));
}

TEST(ScenarioErrors, UnknownPlannerMethod) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot:
    planner: { method: foo }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(
      d, "bad.yaml", 5, 24,
      "'families.Robot.planner.method' must be one of flatness-bspline|reactive, got 'foo'"));
}

TEST(ScenarioErrors, PlannerSettingsOutOfRange) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { planner: { keep_right: 2, evaluation_budget: 10 } }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 2u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 4, 35,
                       "'families.Robot.planner.keep_right' must be in [0, 1.5], got 2"));
  EXPECT_EQ(d[1].where.line, 4);
  EXPECT_EQ(d[1].where.column, 57);
  EXPECT_NE(d[1].message.find("at least max_evaluations (150)"), std::string::npos) << d[1].message;
}

TEST(ScenarioErrors, GoalOfFourNumbers) {
  const std::string yaml = R"(robocoop: 1
name: t
families: { Robot: {} }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [1, 2, 3, 4] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_EQ(d[0].where.line, 5);
  EXPECT_NE(d[0].message.find("goal"), std::string::npos) << d[0].message;
}

TEST(ScenarioErrors, UnknownStopCondition) {
  const std::string yaml = R"(robocoop: 1
name: t
stop_when: sometimes
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 3, 12,
                       "'stop_when' must be one of all_goals_reached|duration, got 'sometimes'"));
}

// --- timing and bounds --------------------------------------------------------------------------

TEST(ScenarioErrors, ControlPeriodNotAWholeMultipleOfThePhysicsStep) {
  const std::string yaml = R"(robocoop: 1
name: t
timing: { physics_dt: 0.01, control_dt: 0.015, strategy_period: 0.03, horizon: 1 }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(
      first_is(d, "bad.yaml", 3, column_of(yaml, 3, "0.015"),
               "'timing.control_dt' (0.015 s) must be a whole multiple of timing.physics_dt"));
}

TEST(ScenarioErrors, StrategyPeriodNotAWholeMultipleOfTheControlPeriod) {
  const std::string yaml = R"(robocoop: 1
name: t
timing:
  control_dt: 0.02
  strategy_period: 0.55
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  EXPECT_TRUE(first_is(
      errors_of(yaml), "bad.yaml", 5, 20,
      "'timing.strategy_period' (0.55 s) must be a whole multiple of timing.control_dt (0.02 s)"));
}

TEST(ScenarioErrors, HorizonShorterThanStrategyPeriod) {
  const std::string yaml = R"(robocoop: 1
name: t
timing: { strategy_period: 0.5, horizon: 0.2 }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 3, column_of(yaml, 3, "0.2"),
                       "'timing.horizon' (0.2 s) must be at least timing.strategy_period"));
}

TEST(ScenarioErrors, BoundsMaxNotAboveMin) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  bounds:
    min: [0, 0]
    max: [10, -1]
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [5, 5, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, 10,
                       "'world.bounds.max' must lie above and right of world.bounds.min"));
}

// --- obstacles and landmarks --------------------------------------------------------------------

TEST(ScenarioErrors, ObstacleBothCircleAndPolygon) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: O1, circle: { center: [5, 5], radius: 1 }, polygon: [[8, 8], [9, 8], [9, 9]] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, 7, "an obstacle is either a 'circle' or a 'polygon'"));
}

TEST(ScenarioErrors, ObstacleNeitherCircleNorPolygon) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: O1 }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, 7, "an obstacle is either a 'circle' or a 'polygon'"));
}

// A symmetric bow-tie: its signed area is zero, and the message should still say that it
// crosses itself (vertices may come in either order, DESIGN.md §6, so "wrong orientation" is no
// help).
TEST(ScenarioErrors, SelfIntersectingPolygon) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: P1, polygon: [[4, 4], [6, 6], [6, 4], [4, 6]] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, column_of(yaml, 5, "[["), "invalid polygon"));
  EXPECT_NE(d[0].message.find("intersects itself"), std::string::npos) << d[0].message;
}

// A bow-tie whose two halves differ in area: Boost.Geometry calls it self-intersecting.
TEST(ScenarioErrors, SelfIntersectingLopsidedPolygon) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: P1, polygon: [[4, 4], [8, 8], [8, 4], [4, 6]] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, column_of(yaml, 5, "[["), "invalid polygon"));
  EXPECT_NE(d[0].message.find("intersects itself"), std::string::npos) << d[0].message;
}

TEST(ScenarioErrors, PolygonWithCollinearVertices) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: P1, polygon: [[4, 4], [5, 4], [6, 4]] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, 26, "invalid polygon"));
}

TEST(ScenarioErrors, PolygonWithTwoVertices) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: P1, polygon: [[4, 4], [6, 6]] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, 26, "invalid polygon: a polygon needs at least 3"));
}

TEST(ScenarioErrors, PolygonVertexNotAPairOfNumbers) {
  const std::string one = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: P1, polygon: [[4, 4], [6], [6, 6]] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  EXPECT_TRUE(first_is(errors_of(one), "bad.yaml", 5, column_of(one, 5, "[6]"),
                       "a polygon vertex must be [x, y]"));
  const std::string text = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: P1, polygon: [[4, 4], [6, four], [6, 6]] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  EXPECT_TRUE(first_is(errors_of(text), "bad.yaml", 5, column_of(text, 5, "[6, four]"),
                       "a polygon vertex must be [x, y]"));
}

TEST(ScenarioErrors, DuplicateObstacleId) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: O1, circle: { center: [5, 5], radius: 1 } }
    - { id: O1, circle: { center: [9, 9], radius: 1 } }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, 13, "duplicate obstacle id 'O1'"));
}

TEST(ScenarioErrors, DuplicateLandmarkId) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  landmarks:
    - { id: L1, position: [10, 25, 2.0] }
    - { id: L1, position: [0, 25] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, 13, "duplicate landmark id 'L1'"));
}

TEST(ScenarioErrors, LandmarkPositionWithFourNumbers) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  landmarks:
    - { id: L1, position: [10, 25, 2.0, 1] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 5, 27,
                       "'world.landmarks.L1.position' must be a list of 2 or 3 numbers, got 4"));
}

// --- robots -------------------------------------------------------------------------------------

TEST(ScenarioErrors, DuplicateRobotId) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
  - { id: R1, family: Robot, pose: [5, 5, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 7, 5, "duplicate robot id 'R1'"));
}

TEST(ScenarioErrors, GroupIdCollidesWithALaterExplicitId) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { group: G, family: Robot, count: 3, layout: grid, origin: [0, 0], spacing: 1 }
  - { id: G2, family: Robot, pose: [0, 5, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 7, 5, "duplicate robot id 'G2'"));
}

TEST(ScenarioErrors, GroupIdCollidesWithAnEarlierExplicitId) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: G1, family: Robot, pose: [0, 5, 0] }
  - { group: G, family: Robot, count: 3, layout: grid, origin: [0, 0], spacing: 1 }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 7, 5, "duplicate robot id 'G1'"));
}

TEST(ScenarioErrors, UnknownFamilyWithSuggestion) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robto, pose: [0, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, 23, "unknown family 'Robto' (did you mean 'Robot'?)"));
}

TEST(ScenarioErrors, UnknownFamilyOfAGroup) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { group: G, family: Drone, count: 2, layout: grid }
)";
  EXPECT_TRUE(first_is(errors_of(yaml), "bad.yaml", 6, column_of(yaml, 6, "Drone"),
                       "unknown family 'Drone'"));
}

TEST(ScenarioErrors, UnknownLeader) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [5, 5] }
  - { id: R2, family: Robot, pose: [-1, 0, 0], leader: R9 }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 7, column_of(yaml, 7, "R9"), "unknown leader 'R9'"));
}

TEST(ScenarioErrors, RobotFollowingItself) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], leader: R1 }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, column_of(yaml, 6, "leader: ") + 8,
                       "robot 'R1' cannot follow itself"));
}

TEST(ScenarioErrors, CycleOfLeaders) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], leader: R2 }
  - { id: R2, family: Robot, pose: [2, 0, 0], leader: R1 }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, column_of(yaml, 6, "leader: ") + 8,
                       "a cycle of leaders: R1 -> R2 -> R1"));
}

// R1 follows into the cycle R2 -> R3 -> R2 but is not part of it: the message should name a
// robot of the cycle.
TEST(ScenarioErrors, CycleOfLeadersNamesARobotOfTheCycle) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], leader: R2 }
  - { id: R2, family: Robot, pose: [2, 0, 0], leader: R3 }
  - { id: R3, family: Robot, pose: [4, 0, 0], leader: R2 }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 7, column_of(yaml, 7, "leader: ") + 8,
                       "a cycle of leaders: R2 -> R3 -> R2"));
}

TEST(ScenarioErrors, FollowerWithAGoal) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [5, 5] }
  - { id: R2, family: Robot, pose: [-1, 0, 0], leader: R1, goal: [4, 4] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 7, column_of(yaml, 7, "[4, 4]"),
                       "a follower (with 'leader') has no goal of its own"));
}

TEST(ScenarioErrors, OffsetWithoutLeader) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], offset: [-1, 1] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, column_of(yaml, 6, "[-1, 1]"),
                       "'offset' applies only to a follower"));
}

// --- placement ----------------------------------------------------------------------------------

TEST(ScenarioErrors, RobotStartsInsideACircle) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: O1, circle: { center: [0, 0], radius: 5 } }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0.5, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 9, column_of(yaml, 9, "pose: ") + 6,
                       "robot 'R1' starts inside obstacle 'O1'"));
}

TEST(ScenarioErrors, RobotStartsInsideAPolygonFromAFile) {
  const TempScenario f("inside.yaml", R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: O1, circle: { center: [20, 20], radius: 1 } }
    - { id: P1, polygon: [[-1, -1], [1, -1], [1, 1], [-1, 1]] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [5, 5, 0] }
  - { id: R2, family: Robot, pose: [0.1, 0, 0] }
)");
  const auto d = file_errors_of(f.path());
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, f.path(), 11, 36, "robot 'R2' starts inside obstacle 'P1'"));
}

TEST(ScenarioErrors, RobotTouchingTheBounds) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  bounds: { min: [-5, -5], max: [5, 5] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [-4.9, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 8, column_of(yaml, 8, "pose: ") + 6,
                       "robot 'R1' starts touching the world's bounds"));
}

// A robot outside the world is said to be outside, not touching the bounds.
TEST(ScenarioErrors, RobotOutsideTheBoundsIsSaidToBeOutside) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  bounds: { min: [-5, -5], max: [5, 5] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [60, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 8, column_of(yaml, 8, "pose: ") + 6,
                       "robot 'R1' starts outside the world's bounds"));
}

// Likewise a goal 95 m outside the world.
TEST(ScenarioErrors, GoalOutsideTheBoundsIsSaidToBeOutside) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  bounds: { min: [-5, -5], max: [5, 5] }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [100, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 8, column_of(yaml, 8, "goal: ") + 6,
                       "the goal of robot 'R1' is outside the world's bounds"));
}

TEST(ScenarioErrors, RobotsOverlappingAtTheStart) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
  - { id: R2, family: Robot, pose: [0.3, 0, 0] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 7, 5, "robot 'R2' overlaps robot 'R1' at the start"));
}

TEST(ScenarioErrors, GoalInsideAnObstacle) {
  const std::string yaml = R"(robocoop: 1
name: t
world:
  obstacles:
    - { id: O1, circle: { center: [5, 0], radius: 1 } }
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [5, 0.5] }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 9, column_of(yaml, 9, "goal: ") + 6,
                       "the goal of robot 'R1' is inside obstacle 'O1'"));
}

// --- tracking, wheels, envelope -----------------------------------------------------------------

TEST(ScenarioErrors, TrackingAndWheelLoopValuesOutOfRange) {
  const struct {
    const char* family;
    const char* value;  // where the error points
    const char* message;
  } cases[] = {
      {"{ tracker: { switching_v: -0.1 } }", "-0.1",
       "'families.Robot.tracker.switching_v' must be >= 0, got -0.1"},
      {"{ tracker: { layer_w: 0 } }", "0 }", "'families.Robot.tracker.layer_w' must be > 0, got 0"},
      {"{ wheels: { motor_time_constant: 0 } }", "0 }",
       "'families.Robot.wheels.motor_time_constant' must be > 0, got 0"},
      {"{ wheels: { input_limit: 0.5 } }", "0.5",
       "'families.Robot.wheels.input_limit' must be in [1, 100], got 0.5"},
      {"{ planner: { envelope: -1 } }", "-1",
       "'families.Robot.planner.envelope' must be >= 0, got -1"},
      {"{ tracker: { method: pid } }", "pid", "'families.Robot.tracker.method'"},
  };
  for (const auto& c : cases) {
    const std::string yaml = std::string("robocoop: 1\nname: t\nfamilies:\n  Robot: ") + c.family +
                             "\nagents:\n  - { id: R1, family: Robot, pose: [0, 0, 0] }\n";
    const auto d = errors_of(yaml);
    ASSERT_EQ(d.size(), 1u) << c.family << "\n" << scenario_test::describe(d);
    EXPECT_TRUE(first_is(d, "bad.yaml", 4, column_of(yaml, 4, c.value), c.message))
        << c.family << "\n"
        << scenario_test::describe(d);
  }
}

// --- disturbances and groups --------------------------------------------------------------------

TEST(ScenarioErrors, DisturbanceOfAnUnknownRobot) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
disturbances:
  - { agent: R9, from: 1, to: 2, v_bias: 0.1 }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 8, 14, "unknown robot 'R9'"));
}

TEST(ScenarioErrors, DisturbanceEndingBeforeItStarts) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
disturbances:
  - { agent: R1, from: 3, to: 3 }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 8, column_of(yaml, 8, "to: ") + 4,
                       "the disturbance must end ('to', 3 s) after it starts ('from', 3 s)"));
}

TEST(ScenarioErrors, RandomGroupThatCannotFit) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { group: G, family: Robot, count: 40, layout: random, area: { min: [0, 0], max: [1, 1] } }
)";
  const auto d = errors_of(yaml);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "bad.yaml", 6, 5, "of group 'G' clear of obstacles and other robots"));
  EXPECT_NE(d[0].message.find("cannot place robot"), std::string::npos) << d[0].message;
}

// --- --set --------------------------------------------------------------------------------------

constexpr const char* kValid = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [5, 0] }
)";

TEST(ScenarioErrors, SetWithoutEquals) {
  LoadOptions options;
  options.overrides = {"radio.loss=0.1", "families.Robot.radius"};
  const auto d = errors_of(kValid, options);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  EXPECT_TRUE(first_is(d, "--set", 2, 1, "expected key=value, got 'families.Robot.radius'"));
}

TEST(ScenarioErrors, SetWithoutKey) {
  LoadOptions options;
  options.overrides = {"=0.3"};
  EXPECT_TRUE(first_is(errors_of(kValid, options), "--set", 1, 1, "expected key=value"));
}

TEST(ScenarioErrors, SetNamingNoSetting) {
  LoadOptions options;
  options.overrides = {"radio.loss=0.1", "seed=3", "families.Robot.radios=0.3"};
  const auto d = errors_of(kValid, options);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  // The implementation points at the start of the argument (the key).
  EXPECT_TRUE(first_is(d, "--set", 3, 1, "'families.Robot.radios' names no setting"));
}

// A misspelt key in the file gets a suggestion; the same one in a --set should too.
TEST(ScenarioErrors, SetWithAMisspeltKeySuggestsTheSetting) {
  LoadOptions options;
  options.overrides = {"families.Robot.radiu=0.3"};
  EXPECT_TRUE(
      first_is(errors_of(kValid, options), "--set", 1, 1, "did you mean 'families.Robot.radius'?"));
}

TEST(ScenarioErrors, SetNamingAnUnknownFamily) {
  LoadOptions options;
  options.overrides = {"families.Drone.radius=0.3"};
  EXPECT_TRUE(first_is(errors_of(kValid, options), "--set", 1, 1,
                       "'families.Drone.radius' names no setting"));
}

TEST(ScenarioErrors, SetWithAValueOfTheWrongType) {
  LoadOptions options;
  options.overrides = {"radio.loss=0.1", "families.Robot.radius=big"};
  const auto d = errors_of(kValid, options);
  ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
  // Column 23 is the 'b' of "families.Robot.radius=big".
  EXPECT_TRUE(first_is(d, "--set", 2, 23, "'families.Robot.radius' must be a number, got 'big'"));
}

TEST(ScenarioErrors, SetWithAValueOutOfRange) {
  LoadOptions options;
  options.overrides = {"radio.loss=1.5"};
  EXPECT_TRUE(first_is(errors_of(kValid, options), "--set", 1, 12,
                       "'radio.loss' must be in [0, 1], got 1.5"));
}

TEST(ScenarioErrors, SetWithAListElementOfTheWrongType) {
  LoadOptions options;
  options.overrides = {"agents.R1.pose=[1, x, 0]"};
  // The element 'x' is the 20th character of the argument.
  EXPECT_TRUE(first_is(errors_of(kValid, options), "--set", 1, 20,
                       "'agents.R1.pose[1]' must be a number, got 'x'"));
}

// `--set key=` gives no value: it should be refused, not silently mean the default (the run
// would record {"families.Robot.radius": null} as its parameters).
TEST(ScenarioErrors, SetWithAnEmptyValue) {
  LoadOptions options;
  options.overrides = {"families.Robot.radius="};
  const auto d = errors_of(kValid, options);
  ASSERT_FALSE(d.empty());
  EXPECT_EQ(d[0].where.file, "--set") << scenario_test::describe(d);
  EXPECT_EQ(d[0].where.line, 1) << scenario_test::describe(d);
  EXPECT_NE(d[0].message.find("families.Robot.radius"), std::string::npos) << d[0].message;
}

// A --set that breaks the timing of a file without `timing:` is reported at the --set, not at
// line 1 of the file, which says nothing about timing.
TEST(ScenarioErrors, SetBreakingTheTimingIsReportedAtTheSet) {
  LoadOptions options;
  options.overrides = {"timing.control_dt=0.015"};
  const auto d = errors_of(kValid, options);
  EXPECT_TRUE(
      first_is(d, "--set", 1, 19, "'timing.control_dt' (0.015 s) must be a whole multiple"));
  for (const Diagnostic& x : d) EXPECT_EQ(x.where.file, "--set") << scenario_test::describe(d);
}

TEST(ScenarioErrors, SetGivenTwice) {
  LoadOptions options;
  options.overrides = {"radio.loss=0.1", "radio.loss=0.2"};
  EXPECT_TRUE(first_is(errors_of(kValid, options), "--set", 2, 1, "'radio.loss' is set twice"));
}

// --- several errors -----------------------------------------------------------------------------

TEST(ScenarioErrors, SeveralIndependentErrorsAreAllReported) {
  const std::string yaml = R"(robocoop: 1
name: t
seeed: 3
radio: { loss: 1.5 }
families:
  Robot:
    radius: 0
    limits: { vmax: 1 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
  - { id: R2, family: Robto, pose: [3, 0, 0] }
)";
  const auto d = errors_of(yaml);
  EXPECT_GT(d.size(), 1u);
  std::set<int> lines;
  for (const Diagnostic& x : d) {
    EXPECT_EQ(x.where.file, "bad.yaml");
    lines.insert(x.where.line);
  }
  EXPECT_EQ(lines, (std::set<int>{3, 4, 7, 8, 11})) << scenario_test::describe(d);
}

TEST(ScenarioErrors, ErrorsInTheFileAndInSetAreReportedTogether) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot: { radius: 0 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)";
  LoadOptions options;
  options.overrides = {"radio.range=-1"};
  const auto d = errors_of(yaml, options);
  ASSERT_EQ(d.size(), 2u) << scenario_test::describe(d);
  bool file = false, set = false;
  for (const Diagnostic& x : d) {
    file = file || (x.where.file == "bad.yaml" && x.where.line == 4);
    set = set || (x.where.file == "--set" && x.where.line == 1 && x.where.column == 13);
  }
  EXPECT_TRUE(file && set) << scenario_test::describe(d);
}

TEST(ScenarioErrors, FormattedAsFileLineColumn) {
  const auto d = errors_of(R"(robocoop: 2
name: t
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0] }
)");
  ASSERT_FALSE(d.empty());
  EXPECT_EQ(format_diagnostic(d[0]).rfind("bad.yaml:1:11: error: ", 0), 0u)
      << format_diagnostic(d[0]);
}

}  // namespace
}  // namespace robocoop::experiments

namespace robocoop::experiments {
namespace {

// A scenario whose Robot family has `localisation: { LOCALISATION }`, with world LANDMARKS.
std::string localised(const std::string& localisation, const std::string& landmarks) {
  return "robocoop: 1\nname: t\nworld: { landmarks: [" + landmarks +
         "] }\nfamilies:\n  Robot: { localisation: { " + localisation +
         " } }\nagents:\n  - { id: R1, family: Robot, pose: [0, 0, 0] }\n";
}

TEST(ScenarioErrors, LandmarkMethodsNeedALandmark) {
  for (const char* method : {"mono-landmark", "ekf-bearing"}) {
    const std::string yaml = localised(std::string("method: ") + method, "");
    const auto d = errors_of(yaml);
    ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
    EXPECT_TRUE(first_is(d, "bad.yaml", 5, column_of(yaml, 5, method),
                         "'families.Robot.localisation.method': this method needs a landmark in "
                         "world.landmarks"))
        << scenario_test::describe(d);
  }
}

TEST(ScenarioErrors, UnknownLandmarkIsAnError) {
  // Whatever the method: a scenario swept over methods says the same everywhere.
  for (const char* method : {"mono-landmark", "odometry"}) {
    const std::string yaml = localised(std::string("method: ") + method + ", landmark: L9",
                                       "{ id: L1, position: [5, 5] }");
    const auto d = errors_of(yaml);
    ASSERT_EQ(d.size(), 1u) << scenario_test::describe(d);
    EXPECT_TRUE(first_is(d, "bad.yaml", 5, column_of(yaml, 5, "L9"),
                         "'families.Robot.localisation.landmark': unknown landmark 'L9'"))
        << scenario_test::describe(d);
  }
}

TEST(ScenarioErrors, MonoLandmarkWindowMustHoldTheWeights) {
  const std::string lm = "{ id: L1, position: [5, 5] }";
  for (const char* settings : {"window: 0.02", "window: 0.3, quadrature: simpson"}) {
    const std::string yaml = localised(std::string("method: mono-landmark, ") + settings, lm);
    const auto d = errors_of(yaml);
    ASSERT_EQ(d.size(), 1u) << settings << scenario_test::describe(d);
    EXPECT_NE(format_diagnostic(d[0]).find("the window must span at least two control periods"),
              std::string::npos)
        << format_diagnostic(d[0]);
  }
  EXPECT_NO_THROW(load_scenario_text(
      localised("method: mono-landmark, window: 0.32, quadrature: simpson", lm), "good.yaml"));
  EXPECT_EQ(errors_of(localised("method: mono-landmark, kappa: 9", lm)).size(), 1u);
}

}  // namespace
}  // namespace robocoop::experiments

namespace robocoop::experiments {
namespace {

TEST(ScenarioErrors, ConnectorSectionIsChecked) {
  const std::string yaml = R"(robocoop: 1
name: t
families:
  Robot:
    connector: { namespace: 9bad, ros: ros3, topics: { odom: "a//b" }, backoff: { initial: 1, max: 0.5 } }
agents:
  - { id: R1, family: Robot, pose: [0, 0], goal: [1, 0], connector: { timeout: -1, topics: { scan: "" } } }
)";
  const auto d = scenario_test::errors_of(yaml);
  ASSERT_EQ(d.size(), 6u) << scenario_test::describe(d);
  EXPECT_TRUE(scenario_test::first_is(d, "bad.yaml", 5, 29, "'9bad' is not a ROS name"));
  const std::string all = scenario_test::describe(d);
  EXPECT_NE(all.find("must be one of ros1|ros2"), std::string::npos) << all;
  EXPECT_NE(all.find("'a//b' is not a ROS name"), std::string::npos) << all;
  EXPECT_NE(all.find("connector.backoff.max' is below 'initial'"), std::string::npos) << all;
  EXPECT_NE(all.find("'agents.R1.connector.timeout' must be in [0.01, 60]"), std::string::npos) << all;
  EXPECT_NE(all.find("a topic name cannot be empty"), std::string::npos) << all;
}

TEST(ScenarioErrors, EachRobotHasItsOwnConnectorTopics) {
  // One namespace for the whole family: the robots would take each other's commands.
  const auto shared = scenario_test::errors_of(R"(robocoop: 1
name: t
families:
  Robot: { connector: { namespace: robot } }
agents:
  - { id: A, family: Robot, pose: [0, 0], goal: [1, 0] }
  - { id: B, family: Robot, pose: [2, 0], goal: [3, 0] }
)");
  ASSERT_FALSE(shared.empty());
  EXPECT_TRUE(scenario_test::first_is(shared, "bad.yaml", 7, 5,
                                      "robot 'B': its cmd_vel topic /robot/cmd_vel is also robot 'A'"));
  // Two readings of one robot on one topic.
  const auto clash = scenario_test::errors_of(R"(robocoop: 1
name: t
families:
  Robot: {}
agents:
  - { id: A, family: Robot, pose: [0, 0], goal: [1, 0], connector: { topics: { scan: odom } } }
)");
  ASSERT_EQ(clash.size(), 1u) << scenario_test::describe(clash);
  EXPECT_TRUE(scenario_test::first_is(clash, "bad.yaml", 6, 5,
                                      "robot 'A': its scan topic /A/odom is also another of its own topics"));
}

}  // namespace
}  // namespace robocoop::experiments
