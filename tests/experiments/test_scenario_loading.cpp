// Scenarios that load (DESIGN.md §6): the shipped triangle, defaults, --set and --seed, group
// layouts and the settings log.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "robocoop/environment/world.hpp"
#include "robocoop/experiments/scenario.hpp"
#include "robocoop/experiments/settings.hpp"
#include "scenario_test_support.hpp"

namespace robocoop::experiments {
namespace {

using Eigen::Vector2d;

constexpr double kEps = 1e-9;

const std::string kTriangle = ROBOCOOP_SOURCE_DIR "/experiments/scenarios/triangle.yaml";

// The least a scenario must say.
constexpr const char* kMinimal = R"(robocoop: 1
name: minimal
families:
  Robot: {}
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [5, 0] }
)";

Scenario load_text(const std::string& text, const LoadOptions& options = {}) {
  try {
    return load_scenario_text(text, "test.yaml", options);
  } catch (const InputError& e) {
    ADD_FAILURE() << "unexpected errors:\n" << scenario_test::describe(e.diagnostics());
    throw;
  }
}

Vector2d position(const AgentSpec& a) {
  return {a.pose.x, a.pose.y};
}

const SettingRecord* find_setting(const SettingsLog& log, const std::string& path) {
  for (const SettingRecord& r : log)
    if (r.path == path) return &r;
  return nullptr;
}

// --- the shipped scenario -----------------------------------------------------------------------

TEST(ScenarioLoading, TriangleLoads) {
  const Scenario sc = load_scenario(kTriangle);
  EXPECT_EQ(sc.file, kTriangle);
  EXPECT_EQ(sc.name, "triangle-formation");
  EXPECT_EQ(sc.seed, 7u);
  EXPECT_DOUBLE_EQ(sc.duration, 120.0);
  EXPECT_EQ(sc.stop_when, StopWhen::all_goals_reached);
  ASSERT_EQ(sc.families.size(), 2u);
  EXPECT_EQ(sc.families[0].name, "Leader");
  EXPECT_EQ(sc.families[1].name, "Follower");
  EXPECT_DOUBLE_EQ(sc.families[0].robot.limits.v_max, 0.35);
  EXPECT_DOUBLE_EQ(sc.families[0].robot.envelope, 1.8);
  EXPECT_DOUBLE_EQ(sc.families[1].robot.limits.v_max, 0.8);
  EXPECT_DOUBLE_EQ(sc.families[1].robot.reactive.influence, 0.5);
  EXPECT_DOUBLE_EQ(sc.families[0].sensors.bearing_noise_std, 0.005);
  EXPECT_EQ(sc.world.obstacles.size(), 4u);
  ASSERT_EQ(sc.world.landmarks.size(), 1u);
  EXPECT_EQ(sc.world.landmarks[0].id, "L1");
  EXPECT_DOUBLE_EQ(sc.world.landmarks[0].position.z(), 2.0);
  EXPECT_DOUBLE_EQ(sc.world.bounds.max.x(), 30.0);
  EXPECT_DOUBLE_EQ(sc.radio.range, 10.0);
  EXPECT_DOUBLE_EQ(sc.radio.latency, 0.05);

  ASSERT_EQ(sc.agents.size(), 3u);
  const AgentSpec& r1 = sc.agents[0];
  EXPECT_EQ(r1.id, "R1");
  EXPECT_EQ(r1.family, 0u);
  EXPECT_FALSE(r1.leader.has_value());
  ASSERT_TRUE(r1.goal.has_value());
  EXPECT_TRUE(r1.goal->isApprox(Vector2d(22, 18)));
  EXPECT_DOUBLE_EQ(r1.pose.theta, 0.7);
  for (std::size_t i : {1u, 2u}) {
    const AgentSpec& f = sc.agents[i];
    EXPECT_EQ(f.family, 1u);
    ASSERT_TRUE(f.leader.has_value()) << f.id;
    EXPECT_EQ(*f.leader, 0u) << f.id;
    EXPECT_FALSE(f.goal.has_value()) << f.id;
  }
  EXPECT_EQ(sc.agents[1].id, "R2");
  EXPECT_TRUE(sc.agents[1].offset.isApprox(Vector2d(-1.0, 1.0)));
  EXPECT_EQ(sc.agents[2].id, "R3");
  EXPECT_TRUE(sc.agents[2].offset.isApprox(Vector2d(-1.0, -1.0)));
  EXPECT_DOUBLE_EQ(sc.agents[2].pose.x, -0.12);
  EXPECT_DOUBLE_EQ(sc.record_every, 0.1);
  EXPECT_DOUBLE_EQ(sc.transient, 5.0);
  EXPECT_EQ(sc.params_json, "{}");
}

TEST(ScenarioLoading, TriangleLocatesItsRobots) {
  const Scenario sc = load_scenario(kTriangle);
  ASSERT_EQ(sc.agents.size(), 3u);
  EXPECT_EQ(sc.agents[0].where.file, kTriangle);
  EXPECT_EQ(sc.agents[0].where.line, 49);
  EXPECT_EQ(sc.agents[0].where.column, 5);
}

// --- defaults -----------------------------------------------------------------------------------

TEST(ScenarioLoading, AGoalMayGiveTheHeadingToArriveWith) {
  const Scenario sc = load_text(R"(robocoop: 1
name: t
families: { Robot: {} }
agents:
  - { id: A, family: Robot, pose: [0, 0], goal: [3, 4, 7.0] }
  - { id: B, family: Robot, pose: [1, 0], goal: [3, 5] }
)");
  ASSERT_EQ(sc.agents.size(), 2u);
  EXPECT_EQ(*sc.agents[0].goal, Eigen::Vector2d(3, 4));
  ASSERT_TRUE(sc.agents[0].goal_heading.has_value());
  EXPECT_NEAR(*sc.agents[0].goal_heading, 7.0 - 2 * M_PI, 1e-12);  // wrapped
  EXPECT_FALSE(sc.agents[1].goal_heading.has_value());
}

TEST(ScenarioLoading, DefaultsWhereTheFileSaysNothing) {
  const Scenario sc = load_text(kMinimal);
  EXPECT_EQ(sc.file, "test.yaml");
  EXPECT_EQ(sc.name, "minimal");
  EXPECT_EQ(sc.seed, 1u);
  EXPECT_DOUBLE_EQ(sc.duration, 60.0);
  EXPECT_EQ(sc.stop_when, StopWhen::all_goals_reached);
  EXPECT_DOUBLE_EQ(sc.timing.physics_dt, 0.01);
  EXPECT_DOUBLE_EQ(sc.timing.control_dt, 0.02);
  EXPECT_DOUBLE_EQ(sc.timing.strategy_period, 0.5);
  EXPECT_DOUBLE_EQ(sc.timing.horizon, 2.0);
  EXPECT_EQ(sc.timing.control_steps, 2u);
  EXPECT_EQ(sc.timing.strategy_steps, 50u);
  EXPECT_TRUE(sc.world.bounds.min.isApprox(Vector2d(-50, -50)));
  EXPECT_TRUE(sc.world.bounds.max.isApprox(Vector2d(50, 50)));
  EXPECT_TRUE(sc.world.obstacles.empty());
  EXPECT_TRUE(sc.world.landmarks.empty());
  EXPECT_DOUBLE_EQ(sc.radio.range, 10.0);
  EXPECT_DOUBLE_EQ(sc.radio.latency, 0.05);
  EXPECT_DOUBLE_EQ(sc.radio.loss, 0.0);
  EXPECT_TRUE(sc.disturbances.empty());
  EXPECT_DOUBLE_EQ(sc.record_every, 0.1);
  EXPECT_DOUBLE_EQ(sc.transient, 5.0);
  EXPECT_EQ(sc.params_json, "{}");

  ASSERT_EQ(sc.families.size(), 1u);
  const FamilySpec& f = sc.families[0];
  EXPECT_EQ(f.name, "Robot");
  EXPECT_EQ(f.model, "unicycle");
  EXPECT_DOUBLE_EQ(f.robot.radius, 0.2);
  EXPECT_DOUBLE_EQ(f.robot.limits.v_max, 0.5);
  EXPECT_DOUBLE_EQ(f.robot.limits.w_max, 1.5);
  EXPECT_EQ(f.robot.localisation, agents::LocalisationMethod::ground_truth);
  EXPECT_EQ(f.robot.planner, agents::PlannerMethod::flatness);
  EXPECT_EQ(f.robot.flatness.control_points, 8);
  EXPECT_EQ(f.robot.flatness.samples, 14);
  EXPECT_DOUBLE_EQ(f.robot.flatness.safety_margin, 0.1);
  EXPECT_EQ(f.robot.tracker, agents::TrackerMethod::sliding_mode);
  EXPECT_DOUBLE_EQ(f.robot.sliding_mode.switching_v, 0.2);
  EXPECT_DOUBLE_EQ(f.robot.sliding_mode.layer_w, 0.05);
  EXPECT_DOUBLE_EQ(f.robot.wheel_loop.motor_time_constant, 0.1);
  EXPECT_DOUBLE_EQ(f.robot.wheel_loop.loop_time_constant, 0.05);
  EXPECT_DOUBLE_EQ(f.robot.envelope, 0.0);
  EXPECT_DOUBLE_EQ(f.robot.reactive.influence, 1.0);
  EXPECT_DOUBLE_EQ(f.robot.kanayama.kx, 2.0);
  EXPECT_DOUBLE_EQ(f.robot.kanayama.ky, 8.0);
  EXPECT_DOUBLE_EQ(f.robot.kanayama.ktheta, 5.66);
  EXPECT_DOUBLE_EQ(f.robot.goal_tolerance, 0.1);
  EXPECT_EQ(f.sensors.range.beams, 24);
  EXPECT_EQ(f.scan_steps, 10u);  // 10 Hz scans at 0.02 s control steps of 2 physics steps
  EXPECT_EQ(f.robot.safety.method, agents::SafetyMethod::barrier);
  EXPECT_DOUBLE_EQ(f.robot.safety.barrier.gain, 4.0);
  EXPECT_DOUBLE_EQ(f.robot.safety.memory, 2.0);
  EXPECT_DOUBLE_EQ(f.robot.wheels.max_speed, 12.0);  // enough for the default limits

  ASSERT_EQ(sc.agents.size(), 1u);
  EXPECT_EQ(sc.agents[0].id, "R1");
  EXPECT_FALSE(sc.agents[0].leader.has_value());
  EXPECT_TRUE(sc.agents[0].offset.isZero());
  EXPECT_TRUE(sc.agents[0].group.empty());
}

// The wheels' top speed, when not given, lets the robot reach its own limits: v_max straight
// on, w_max on the spot (before 0.10.0 it was 12 rad/s whatever the limits: 0.6 m/s with the
// default wheels). Given wheels that cannot reach the limits load, with a warning where they
// are given.
TEST(ScenarioLoading, TheWheelsLetTheRobotReachItsLimits) {
  std::string text = kMinimal;
  text.replace(text.find("Robot: {}"), 9, "Robot: { limits: { v_max: 1.0, w_max: 3.0 } }");
  const FamilySpec fast = load_text(text).families[0];
  EXPECT_DOUBLE_EQ(fast.robot.wheels.max_speed, 20.0);  // 1.0 m/s on wheels of 0.05 m
  text = kMinimal;
  text.replace(text.find("Robot: {}"), 9, "Robot: { limits: { v_max: 0.3, w_max: 6.0 } }");
  EXPECT_DOUBLE_EQ(load_text(text).families[0].robot.wheels.max_speed, 18.0);  // 6 x 0.15 / 0.05
  text = kMinimal;
  text.replace(text.find("Robot: {}"), 9,
               "Robot: { limits: { v_max: 1.0, w_max: 6.0 },\n           wheels: { max_speed: 12 } }");
  const Scenario capped = load_text(text);
  EXPECT_DOUBLE_EQ(capped.families[0].robot.wheels.max_speed, 12.0);
  ASSERT_EQ(capped.warnings.size(), 2u);
  EXPECT_EQ(capped.warnings[0].where.line, 5);
  EXPECT_NE(capped.warnings[0].message.find("0.6 m/s, below limits.v_max (1 m/s)"), std::string::npos)
      << capped.warnings[0].message;
  EXPECT_NE(capped.warnings[1].message.find("4 rad/s at most, below limits.w_max (6 rad/s)"), std::string::npos)
      << capped.warnings[1].message;
}

TEST(ScenarioLoading, MethodsDefaultToGroundTruthFlatnessSlidingMode) {
  SettingsLog log;
  LoadOptions options;
  options.log = &log;
  load_text(kMinimal, options);
  const struct {
    const char* path;
    const char* value;
  } expected[] = {{"families.Robot.localisation.method", "ground-truth"},
                  {"families.Robot.planner.method", "flatness-bspline"},
                  {"families.Robot.tracker.method", "sliding-mode"},
                  {"families.Robot.model", "unicycle"}};
  for (const auto& e : expected) {
    const SettingRecord* r = find_setting(log, e.path);
    ASSERT_NE(r, nullptr) << e.path;
    EXPECT_EQ(r->value, e.value) << e.path;
    EXPECT_EQ(r->default_text, e.value) << e.path;
    EXPECT_EQ(r->source, SettingSource::default_value) << e.path;
  }
}

TEST(ScenarioLoading, TimingDerivesTheStepCounts) {
  const Scenario sc = load_text(R"(robocoop: 1
name: t
timing: { physics_dt: 0.005, control_dt: 0.025, strategy_period: 0.25, horizon: 1 }
families:
  Robot: {}
agents:
  - { id: R1, family: Robot, pose: [0, 0] }
)");
  EXPECT_EQ(sc.timing.control_steps, 5u);
  EXPECT_EQ(sc.timing.strategy_steps, 50u);
  EXPECT_DOUBLE_EQ(sc.agents[0].pose.theta, 0.0);
}

// --- --set and --seed ---------------------------------------------------------------------------

constexpr const char* kWithGroup = R"(robocoop: 1
name: group
seed: 7
families:
  Robot: { radius: 0.2 }
agents:
  - { id: R1, family: Robot, pose: [0, -5, 0], goal: [5, -5] }
  - { group: G, family: Robot, count: 3, layout: grid, origin: [0, 0], spacing: 1 }
)";

TEST(ScenarioLoading, SetChangesAFamilySetting) {
  LoadOptions options;
  options.overrides = {"families.Robot.radius=0.3"};
  const Scenario sc = load_text(kWithGroup, options);
  EXPECT_DOUBLE_EQ(sc.families[0].robot.radius, 0.3);
}

TEST(ScenarioLoading, SetChangesTheSizeOfAGroup) {
  LoadOptions options;
  options.overrides = {"agents.G.count=5"};
  const Scenario sc = load_text(kWithGroup, options);
  ASSERT_EQ(sc.agents.size(), 6u);
  EXPECT_EQ(sc.agents.back().id, "G5");
  EXPECT_EQ(sc.agents.back().group, "G");
}

TEST(ScenarioLoading, SetAddressesARobotById) {
  LoadOptions options;
  options.overrides = {"agents.R1.pose=[1, -4, 0.5]"};
  const Scenario sc = load_text(kWithGroup, options);
  EXPECT_DOUBLE_EQ(sc.agents[0].pose.x, 1.0);
  EXPECT_DOUBLE_EQ(sc.agents[0].pose.y, -4.0);
  EXPECT_DOUBLE_EQ(sc.agents[0].pose.theta, 0.5);
}

TEST(ScenarioLoading, SetAKeyAbsentFromTheFile) {
  LoadOptions options;
  options.overrides = {"radio.loss=0.25", "timing.horizon=3", "metrics.transient=2"};
  const Scenario sc = load_text(kMinimal, options);
  EXPECT_DOUBLE_EQ(sc.radio.loss, 0.25);
  EXPECT_DOUBLE_EQ(sc.radio.range, 10.0);
  EXPECT_DOUBLE_EQ(sc.timing.horizon, 3.0);
  EXPECT_DOUBLE_EQ(sc.transient, 2.0);
}

TEST(ScenarioLoading, SeedOptionOverridesTheFile) {
  EXPECT_EQ(load_text(kWithGroup).seed, 7u);
  LoadOptions options;
  options.seed = 42;
  EXPECT_EQ(load_text(kWithGroup, options).seed, 42u);
}

TEST(ScenarioLoading, ParamsJsonHoldsTheOverrides) {
  LoadOptions options;
  options.overrides = {"families.Robot.radius=0.3", "agents.G.count=5", "name=renamed",
                       "world.bounds.max=[60, 70]", "stop_when='duration'"};
  const Scenario sc = load_text(kWithGroup, options);
  EXPECT_EQ(sc.name, "renamed");
  EXPECT_EQ(sc.stop_when, StopWhen::duration);
  const nlohmann::json j = nlohmann::json::parse(sc.params_json);
  ASSERT_TRUE(j.is_object()) << sc.params_json;
  EXPECT_EQ(j.size(), 5u) << sc.params_json;
  ASSERT_TRUE(j.at("families.Robot.radius").is_number()) << sc.params_json;
  EXPECT_DOUBLE_EQ(j.at("families.Robot.radius").get<double>(), 0.3);
  ASSERT_TRUE(j.at("agents.G.count").is_number()) << sc.params_json;
  EXPECT_DOUBLE_EQ(j.at("agents.G.count").get<double>(), 5.0);
  EXPECT_EQ(j.at("name"), "renamed");
  ASSERT_TRUE(j.at("world.bounds.max").is_array()) << sc.params_json;
  EXPECT_EQ(j.at("world.bounds.max"), nlohmann::json::parse("[60, 70]")) << sc.params_json;
  EXPECT_EQ(j.at("stop_when"), "duration");
}

// --- groups -------------------------------------------------------------------------------------

TEST(ScenarioGroups, CircleLayoutWithAntipodalGoals) {
  const Scenario sc = load_text(R"(robocoop: 1
name: circle
families:
  Robot: { radius: 0.2 }
agents:
  - { group: C, family: Robot, count: 8, layout: circle, center: [10, 5], radius: 4,
      goals: antipodal }
)");
  ASSERT_EQ(sc.agents.size(), 8u);
  const Vector2d c(10, 5);
  for (std::size_t k = 0; k < sc.agents.size(); ++k) {
    const AgentSpec& a = sc.agents[k];
    SCOPED_TRACE(a.id);
    std::string id = "C";
    id += std::to_string(k + 1);
    EXPECT_EQ(a.id, id);
    EXPECT_EQ(a.group, "C");
    const Vector2d p = position(a);
    EXPECT_NEAR((p - c).norm(), 4.0, kEps);
    const double phi = 2.0 * std::numbers::pi * static_cast<double>(k) / 8.0;
    EXPECT_TRUE(p.isApprox(c + 4.0 * Vector2d(std::cos(phi), std::sin(phi)), kEps));
    const Vector2d toward = (c - p).normalized();
    EXPECT_NEAR(std::cos(a.pose.theta), toward.x(), kEps);
    EXPECT_NEAR(std::sin(a.pose.theta), toward.y(), kEps);
    ASSERT_TRUE(a.goal.has_value());
    EXPECT_TRUE(a.goal->isApprox(2.0 * c - p, kEps));
    EXPECT_FALSE(a.leader.has_value());
  }
}

TEST(ScenarioGroups, GridLayoutPositionsAndColumns) {
  const Scenario sc = load_text(R"(robocoop: 1
name: grid
families:
  Robot: { radius: 0.2 }
agents:
  - { group: G, family: Robot, count: 5, layout: grid, origin: [1, 2], spacing: 2, columns: 2,
      heading: 0.5 }
  - { group: H, family: Robot, count: 9, layout: grid, origin: [20, 20] }
)");
  ASSERT_EQ(sc.agents.size(), 14u);
  const std::vector<Vector2d> expected = {{1, 2}, {3, 2}, {1, 4}, {3, 4}, {1, 6}};
  for (std::size_t k = 0; k < expected.size(); ++k) {
    SCOPED_TRACE(sc.agents[k].id);
    EXPECT_TRUE(position(sc.agents[k]).isApprox(expected[k], kEps));
    EXPECT_DOUBLE_EQ(sc.agents[k].pose.theta, 0.5);
    EXPECT_FALSE(sc.agents[k].goal.has_value());
  }
  // Without columns, a square: 3 columns for 9 robots, at the default spacing of 1.
  for (std::size_t k = 0; k < 9; ++k) {
    const AgentSpec& a = sc.agents[5 + k];
    SCOPED_TRACE(a.id);
    std::string id = "H";
    id += std::to_string(k + 1);
    EXPECT_EQ(a.id, id);
    EXPECT_TRUE(position(a).isApprox(
        Vector2d(20.0 + static_cast<double>(k % 3), 20.0 + static_cast<double>(k / 3)), kEps));
  }
}

TEST(ScenarioGroups, GoalOffsetShiftsEveryStart) {
  const Scenario sc = load_text(R"(robocoop: 1
name: offset
families:
  Robot: { radius: 0.2 }
agents:
  - { group: G, family: Robot, count: 4, layout: grid, origin: [0, 0], goal_offset: [10, -1] }
)");
  ASSERT_EQ(sc.agents.size(), 4u);
  for (const AgentSpec& a : sc.agents) {
    SCOPED_TRACE(a.id);
    ASSERT_TRUE(a.goal.has_value());
    EXPECT_TRUE(a.goal->isApprox(position(a) + Vector2d(10, -1), kEps));
  }
}

TEST(ScenarioGroups, GoalsAndGoalOffsetTogetherAreAnError) {
  const std::string yaml = R"(robocoop: 1
name: offset
families:
  Robot: { radius: 0.2 }
agents:
  - { group: G, family: Robot, count: 4, layout: grid, goals: antipodal, goal_offset: [1, 0] }
)";
  const auto d = scenario_test::errors_of(yaml);
  EXPECT_TRUE(scenario_test::first_is(d, "bad.yaml", 6, scenario_test::column_of(yaml, 6, "[1, 0]"),
                                      "give either 'goals' or 'goal_offset'"));
}

constexpr const char* kRandom = R"(robocoop: 1
name: random
seed: 3
world:
  obstacles:
    - { id: O1, circle: { center: [5, 5], radius: 2 } }
    - { id: P1, polygon: [[0, 8], [3, 8], [3, 10], [0, 10]] }
families:
  Robot: { radius: 0.25 }
agents:
  - { group: G, family: Robot, count: 12, layout: random, area: { min: [0, 0], max: [10, 10] },
      goals: random }
)";

std::vector<Vector2d> positions_of(const Scenario& sc) {
  std::vector<Vector2d> out;
  for (const AgentSpec& a : sc.agents) out.push_back(position(a));
  return out;
}

TEST(ScenarioGroups, RandomLayoutIsDeterministicForASeed) {
  const Scenario a = load_text(kRandom);
  const Scenario b = load_text(kRandom);
  ASSERT_EQ(a.agents.size(), 12u);
  ASSERT_EQ(b.agents.size(), 12u);
  for (std::size_t k = 0; k < a.agents.size(); ++k) {
    EXPECT_EQ(position(a.agents[k]), position(b.agents[k])) << k;
    EXPECT_EQ(a.agents[k].pose.theta, b.agents[k].pose.theta) << k;
    ASSERT_TRUE(a.agents[k].goal && b.agents[k].goal) << k;
    EXPECT_EQ(*a.agents[k].goal, *b.agents[k].goal) << k;
  }
}

TEST(ScenarioGroups, RandomLayoutDependsOnTheSeed) {
  LoadOptions options;
  options.seed = 4;
  const auto a = positions_of(load_text(kRandom));
  const auto b = positions_of(load_text(kRandom, options));
  ASSERT_EQ(a.size(), b.size());
  std::size_t same = 0;
  for (std::size_t k = 0; k < a.size(); ++k) same += (a[k] - b[k]).norm() < 1e-6 ? 1 : 0;
  EXPECT_EQ(same, 0u);
}

TEST(ScenarioGroups, RandomLayoutIsClearOfObstaclesAndOfEachOther) {
  for (std::uint64_t seed : {1u, 2u, 3u, 17u}) {
    SCOPED_TRACE(seed);
    LoadOptions options;
    options.seed = seed;
    const Scenario sc = load_text(kRandom, options);
    ASSERT_EQ(sc.agents.size(), 12u);
    const double r = sc.families[0].robot.radius;
    for (std::size_t i = 0; i < sc.agents.size(); ++i) {
      const Vector2d p = position(sc.agents[i]);
      EXPECT_GE(p.x(), 0.0);
      EXPECT_LE(p.x(), 10.0);
      EXPECT_GE(p.y(), 0.0);
      EXPECT_LE(p.y(), 10.0);
      EXPECT_GE(std::abs(sc.agents[i].pose.theta), 0.0);
      EXPECT_LE(std::abs(sc.agents[i].pose.theta), std::numbers::pi);
      for (const environment::Obstacle& o : sc.world.obstacles)
        EXPECT_GT(environment::signed_distance(p, o), r) << sc.agents[i].id << " " << o.id;
      ASSERT_TRUE(sc.agents[i].goal.has_value());
      for (const environment::Obstacle& o : sc.world.obstacles)
        EXPECT_GT(environment::signed_distance(*sc.agents[i].goal, o), r) << sc.agents[i].id;
      for (std::size_t j = i + 1; j < sc.agents.size(); ++j)
        EXPECT_GE((position(sc.agents[j]) - p).norm(), 2.0 * r)
            << sc.agents[i].id << " " << sc.agents[j].id;
    }
  }
}

// --- the settings log ---------------------------------------------------------------------------

TEST(ScenarioSettingsLog, RecordsDefaultsAndSources) {
  SettingsLog log;
  LoadOptions options;
  options.log = &log;
  options.overrides = {"radio.range=12"};
  load_text(kWithGroup, options);

  const SettingRecord* radius = find_setting(log, "families.Robot.radius");
  ASSERT_NE(radius, nullptr);
  EXPECT_EQ(radius->pattern, "families.<family>.radius");
  EXPECT_EQ(radius->default_text, "0.2");
  EXPECT_EQ(radius->value, "0.2");
  EXPECT_EQ(radius->source, SettingSource::file);
  EXPECT_NE(radius->type.find("number"), std::string::npos) << radius->type;
  EXPECT_FALSE(radius->doc.empty());

  const SettingRecord* loss = find_setting(log, "radio.loss");
  ASSERT_NE(loss, nullptr);
  EXPECT_EQ(loss->pattern, "radio.loss");
  EXPECT_EQ(loss->default_text, "0");
  EXPECT_EQ(loss->value, "0");
  EXPECT_EQ(loss->source, SettingSource::default_value);

  const SettingRecord* range = find_setting(log, "radio.range");
  ASSERT_NE(range, nullptr);
  EXPECT_EQ(range->default_text, "10");
  EXPECT_EQ(range->value, "12");
  EXPECT_EQ(range->source, SettingSource::command_line);

  const SettingRecord* count = find_setting(log, "agents.G.count");
  ASSERT_NE(count, nullptr);
  EXPECT_EQ(count->pattern, "agents.<group>.count");
  EXPECT_EQ(count->value, "3");
  EXPECT_EQ(count->source, SettingSource::file);

  const SettingRecord* pose = find_setting(log, "agents.R1.pose");
  ASSERT_NE(pose, nullptr);
  EXPECT_EQ(pose->pattern, "agents.<id>.pose");
  EXPECT_EQ(pose->value, "[0, -5, 0]");
}

TEST(ScenarioSettingsLog, RequiredSettingsHaveNoDefault) {
  SettingsLog log;
  LoadOptions options;
  options.log = &log;
  load_text(kMinimal, options);
  const SettingRecord* name = find_setting(log, "name");
  ASSERT_NE(name, nullptr);
  // No default value: empty, or the "(required)" that --explain prints in its place.
  EXPECT_TRUE(name->default_text.empty() || name->default_text == "(required)")
      << name->default_text;
  EXPECT_EQ(name->value, "minimal");
  EXPECT_EQ(name->source, SettingSource::file);
  const SettingRecord* physics = find_setting(log, "timing.physics_dt");
  ASSERT_NE(physics, nullptr);
  EXPECT_EQ(physics->default_text, "0.01");
  EXPECT_EQ(physics->source, SettingSource::default_value);
}

// --- car-like families ------------------------------------------------------------------------

TEST(ScenarioLoading, CarLikeFamilyWithItsDefaults) {
  // `model: car-like` gives the robot its geometry (wheelbase 0.3 m, steer_max 0.6 rad by
  // default) and the settings log lists both; a unicycle family has none.
  SettingsLog log;
  LoadOptions options;
  options.log = &log;
  const Scenario sc = load_text(R"(robocoop: 1
name: cars
families:
  Car: { model: car-like }
  Robot: {}
agents:
  - { id: C1, family: Car, pose: [0, 0, 0], goal: [5, 0] }
  - { id: R1, family: Robot, pose: [0, 3, 0], goal: [5, 3] }
)",
                                options);
  ASSERT_EQ(sc.families.size(), 2u);
  EXPECT_EQ(sc.families[0].model, "car-like");  // what the agents table's model column records
  ASSERT_TRUE(sc.families[0].robot.car_like.has_value());
  EXPECT_EQ(sc.families[0].robot.car_like->wheelbase, 0.3);
  EXPECT_EQ(sc.families[0].robot.car_like->steer_max, 0.6);
  EXPECT_EQ(sc.families[1].model, "unicycle");
  EXPECT_FALSE(sc.families[1].robot.car_like.has_value());
  const SettingRecord* wheelbase = find_setting(log, "families.Car.wheelbase");
  ASSERT_NE(wheelbase, nullptr);
  EXPECT_EQ(wheelbase->pattern, "families.<family>.wheelbase");
  EXPECT_EQ(wheelbase->default_text, "0.3");
  EXPECT_EQ(wheelbase->source, SettingSource::default_value);
  const SettingRecord* steer = find_setting(log, "families.Car.limits.steer_max");
  ASSERT_NE(steer, nullptr);
  EXPECT_EQ(steer->default_text, "0.6");
  EXPECT_FALSE(steer->doc.empty());
  // Not for the unicycle, and the car has no wheel settings.
  EXPECT_EQ(find_setting(log, "families.Robot.wheelbase"), nullptr);
  EXPECT_EQ(find_setting(log, "families.Robot.limits.steer_max"), nullptr);
  EXPECT_EQ(find_setting(log, "families.Car.wheels.base"), nullptr);
  EXPECT_NE(find_setting(log, "families.Robot.wheels.base"), nullptr);
}

TEST(ScenarioLoading, CarLikeSettingsFromTheFileAndTheCommandLine) {
  LoadOptions options;
  options.overrides = {"families.Robot.limits.steer_max=0.4"};
  const Scenario sc = load_text(R"(robocoop: 1
name: cars
families:
  Robot: { model: car-like, wheelbase: 0.5, limits: { steer_max: 0.2 } }
agents:
  - { id: C1, family: Robot, pose: [0, 0, 0], goal: [5, 0] }
)",
                                options);
  ASSERT_TRUE(sc.families[0].robot.car_like.has_value());
  EXPECT_EQ(sc.families[0].robot.car_like->wheelbase, 0.5);
  EXPECT_EQ(sc.families[0].robot.car_like->steer_max, 0.4);
  EXPECT_NEAR(sc.families[0].robot.car_like->max_curvature(), std::tan(0.4) / 0.5, kEps);
}

TEST(ScenarioLoading, ShippedCarLikeScenario) {
  const Scenario sc = load_scenario(ROBOCOOP_SOURCE_DIR "/experiments/scenarios/car-like.yaml");
  EXPECT_EQ(sc.agents.size(), 2u);
  for (const FamilySpec& f : sc.families) {
    EXPECT_EQ(f.model, "car-like");
    EXPECT_TRUE(f.robot.car_like.has_value());
    EXPECT_EQ(f.robot.planner, agents::PlannerMethod::flatness);
  }
}

}  // namespace
}  // namespace robocoop::experiments

namespace robocoop::experiments {
namespace {

TEST(ScenarioLoading, ConnectorSectionsPerFamilyAndPerRobot) {
  // docs/connector.md: a family's section, a robot's own over it, the namespace defaulting to
  // the robot's id.
  const Scenario sc = load_text(R"(robocoop: 1
name: t
families:
  Robot:
    connector: { ros: ros1, twist_stamped: true, timeout: 0.5, topics: { odom: odometry/filtered } }
agents:
  - { id: A, family: Robot, pose: [0, 0], goal: [3, 4] }
  - { id: B, family: Robot, pose: [1, 0], goal: [3, 5],
      connector: { namespace: turtle2, topics: { cmd_vel: cmd_vel_safe, scan: /turtle2_scan },
                   backoff: { max: 5 } } }
)");
  namespace cn = environment::connectors;
  const cn::ConnectorConfig a = connector_of(sc, 0), b = connector_of(sc, 1);
  EXPECT_EQ(a.ns, "A");
  EXPECT_EQ(a.ros, cn::RosVersion::ros1);
  EXPECT_TRUE(a.twist_stamped);
  EXPECT_EQ(a.timeout, 0.5);
  EXPECT_EQ(cn::resolve_topic(a.ns, a.odom), "/A/odometry/filtered");
  EXPECT_EQ(cn::resolve_topic(a.ns, a.cmd_vel), "/A/cmd_vel");
  EXPECT_EQ(b.ns, "turtle2");
  EXPECT_EQ(b.ros, cn::RosVersion::ros1);  // inherited
  EXPECT_EQ(b.timeout, 0.5);
  EXPECT_EQ(cn::resolve_topic(b.ns, b.cmd_vel), "/turtle2/cmd_vel_safe");
  EXPECT_EQ(cn::resolve_topic(b.ns, b.odom), "/turtle2/odometry/filtered");
  EXPECT_EQ(cn::resolve_topic(b.ns, b.scan), "/turtle2_scan");
  EXPECT_EQ(b.backoff_max, 5.0);
  EXPECT_EQ(b.backoff_initial, 0.1);
  const Scenario plain = load_text(R"(robocoop: 1
name: t
families: { Robot: {} }
agents: [{ id: R7, family: Robot, pose: [0, 0], goal: [1, 0] }]
)");
  const cn::ConnectorConfig d = connector_of(plain, 0);
  EXPECT_EQ(cn::resolve_topic(d.ns, d.odom), "/R7/odom");
  EXPECT_EQ(cn::resolve_topic(d.ns, d.swarm), "/robocoop/swarm");
  EXPECT_EQ(d.ros, cn::RosVersion::ros2);
  EXPECT_FALSE(d.twist_stamped);
  EXPECT_EQ(d.timeout, 0.3);
}

}  // namespace
}  // namespace robocoop::experiments
