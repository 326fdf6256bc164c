// The flatness planner in whole runs of the shipped scenarios: antipodal swaps reach every goal
// without a collision, within the limits, also when the radio loses messages; the recorder has
// the planned trajectory of each robot.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "run_test_support.hpp"

namespace robocoop::experiments {
namespace {

using run_support::Outcome;

Outcome run(const std::string& file, std::vector<std::string> overrides = {}) {
  // Every control step recorded: the limits are checked on all.
  overrides.push_back("record.every=0.02");
  return run_support::run_shipped(file, std::move(overrides));
}

// The issue's acceptance of a swap: every robot at its goal, no collision, at least two radii
// apart at all times, makespan within 1.5 x the straight-line bound, the limits respected by
// what the robots did (the recorded true speeds).
void expect_clean_swap(const Outcome& o, int robots, double lower_bound) {
  EXPECT_EQ(o.metric("goals_reached"), robots);
  EXPECT_EQ(o.metric("collisions_robot"), 0.0);
  EXPECT_EQ(o.metric("collisions_obstacle"), 0.0);
  EXPECT_GE(o.metric("min_separation_m"), 2 * 0.2);
  EXPECT_LE(o.metric("makespan_s"), 1.5 * lower_bound);
  EXPECT_GT(o.metric("planner_solves"), 0.0);
  double fastest = 0.0, quickest_turn = 0.0;
  for (const PoseRow& p : o.rows.poses_) {
    ASSERT_TRUE(std::isfinite(p.v) && std::isfinite(p.w) && std::isfinite(p.x) && std::isfinite(p.y));
    fastest = std::max(fastest, std::abs(p.v));
    quickest_turn = std::max(quickest_turn, std::abs(p.w));
  }
  EXPECT_LE(fastest, 0.5 + 1e-9);
  EXPECT_LE(quickest_turn, 1.5 + 1e-9);
  EXPECT_GT(fastest, 0.4);  // they did drive
}

TEST(PlanningRuns, EightRobotSwapIsCollisionFree) {
  const Outcome o = run("swap-8.yaml");
  expect_clean_swap(o, 8, 12.0 / 0.5);
}

TEST(PlanningRuns, SixteenRobotSwapMeetsTheTargets) {
  const Outcome o = run("swap-16.yaml");
  expect_clean_swap(o, 16, 12.0 / 0.5);
  // Decentralised: the robots did meet conflicts and planned around them.
  EXPECT_GT(o.metric("planner_solves"), 16 * 2 * 24 / 0.5 * 0.5);
}

TEST(PlanningRuns, ThirtyTwoRobotSwapIsCollisionFree) {
  const Outcome o = run("swap-32.yaml");
  expect_clean_swap(o, 32, 16.0 / 0.5);
}

TEST(PlanningRuns, WithoutKeepingRightTheEightRobotSwapJams) {
  // What keep_right is for (docs/planning.md): the seed's planner alone deadlocks at the centre.
  // By t = 30 s the robots keeping right have all arrived without one failed solve, and the
  // safety layer never had to hold one back; the others are still stuck there, pressing on
  // each other (their sections, with the separation a penalty where it cannot hold, held back
  // by the safety layer thousands of times).
  const Outcome o = run("swap-8.yaml", {"families.Robot.planner.keep_right=0", "duration=30"});
  EXPECT_EQ(o.metric("goals_reached"), 0.0);
  EXPECT_GT(o.metric("safety_interventions"), 1000.0);
  const Outcome right = run("swap-8.yaml", {"duration=30"});
  EXPECT_EQ(right.metric("goals_reached"), 8.0);
  EXPECT_EQ(right.metric("planner_failures"), 0.0);
  EXPECT_EQ(right.metric("safety_interventions"), 0.0);
}

TEST(PlanningRuns, ConflictsAreResolvedUnderTenPercentMessageLoss) {
  const Outcome o = run("swap-8.yaml", {"radio.loss=0.1"});
  expect_clean_swap(o, 8, 12.0 / 0.5);
}

TEST(PlanningRuns, TheRecorderHasEachRobotsPlannedTrajectory) {
  const Outcome o = run("swap-8.yaml");
  // x_ref, y_ref: where the planned section puts the robot at that time; it starts on the
  // robot and ends on its goal, and the robot tracks it closely.
  std::map<std::uint32_t, std::vector<const PoseRow*>> by_agent;
  for (const PoseRow& p : o.rows.poses_) by_agent[p.agent].push_back(&p);
  ASSERT_EQ(by_agent.size(), 8u);
  for (const auto& [agent, rows] : by_agent) {
    double worst = 0.0;
    for (const PoseRow* p : rows) {
      ASSERT_TRUE(p->x_ref && p->y_ref) << agent << " at " << p->t;
      worst = std::max(worst, std::hypot(*p->x_ref - p->x, *p->y_ref - p->y));
    }
    EXPECT_LT(worst, 0.1) << agent;
    const PoseRow& first = *rows.front();
    const PoseRow& last = *rows.back();
    EXPECT_NEAR(*first.x_ref, first.x, 1e-9);
    // The run stops as the last robot comes within the goal tolerance (0.1 m) of its goal.
    EXPECT_LT(std::hypot(*last.x_ref + first.x, *last.y_ref + first.y), 0.15);  // antipodal goal
  }
}

TEST(PlanningRuns, TheSeedsTriangleLeaderPlansItsWayAmongTheObstacles) {
  const Outcome o = run("triangle.yaml");
  EXPECT_EQ(o.metric("goals_reached"), 1.0);
  EXPECT_EQ(o.metric("collisions_robot"), 0.0);
  EXPECT_EQ(o.metric("collisions_obstacle"), 0.0);
  EXPECT_EQ(o.metric("planner_failures"), 0.0);
  EXPECT_GT(o.metric("min_clearance_m"), 0.05);
}

// Two robots at rest face to face, 0.45 m apart centre to centre (inside the separation), each
// goal behind the other: a known limit until 0.10.0 (both stood braking for good, 232 failed
// plans). Now each turns to a way out on its right when no section is found, and they pass.
// The planner alone (no cooperation).
TEST(PlanningRuns, TwoRobotsAtRestFaceToFaceGetPastEachOther) {
  const Scenario sc = load_scenario_text(R"(robocoop: 1
name: face-to-face
duration: 60
families:
  Robot: { limits: { v_max: 0.6, w_max: 1.5 } }
agents:
  - { id: A, family: Robot, pose: [0, 0, 0], goal: [4, 0] }
  - { id: B, family: Robot, pose: [0.45, 0, 3.14159], goal: [-3.55, 0] }
ioda: { interactions: )" ROBOCOOP_SOURCE_DIR R"(/experiments/ioda/robots.interactions,
        matrix: )" ROBOCOOP_SOURCE_DIR R"(/experiments/ioda/no-cooperation.matrix }
)",
                                         "face-to-face.yaml");
  const Outcome o = run_support::run_recorded(sc);
  EXPECT_EQ(o.metric("goals_reached"), 2.0);
  EXPECT_EQ(o.metric("collisions_robot"), 0.0);
  EXPECT_LE(o.metric("makespan_s"), 30.0);
  EXPECT_LE(o.metric("planner_failures"), 20.0);
}

}  // namespace
}  // namespace robocoop::experiments
