// The shipped strategies' other rules, through the engine: updates, the conditions of the seed
// table's Cooperate (seed-table.*) and the policies it uses, FollowLeader (configured and
// local-leader rule), EndCooperation, StopAtGoal and SaveEnergy (the default's).
#include <gtest/gtest.h>

#include "robocoop/interactions/robot_library.hpp"
#include "strategy_fixture.hpp"

namespace robocoop::interactions::testing {
namespace {

using Eigen::Vector2d;

// A neighbour that would be cooperated with: more satisfied and ahead on the way to the goal.
constexpr double kBetter = 0.75;

TEST_F(SeedTableFixture, UpdatesRunFirstByPriorityAndAreRecorded) {
  const Outcome out = decide({neighbour(1, {3, 0}, kBetter)});
  ASSERT_GE(out.decisions.size(), 3u);
  EXPECT_EQ(out.decisions[0].interaction, "Localise");
  EXPECT_EQ(out.decisions[1].interaction, "Perceive");
  EXPECT_EQ(out.decisions[2].interaction, "Broadcast");
  for (int k = 0; k < 3; ++k) {
    EXPECT_EQ(out.decisions[k].policy, "UPDATE");
    EXPECT_TRUE(out.decisions[k].targets.empty());
    EXPECT_DOUBLE_EQ(out.decisions[k].t, now);
  }
  EXPECT_DOUBLE_EQ(out.decisions[0].priority, 30);
  // Perceive computed f_S from the scan, Localise f_A, Broadcast shared both.
  EXPECT_DOUBLE_EQ(out.state.satisfaction, 0.25);
  EXPECT_DOUBLE_EQ(out.state.fulfilment, 0.0);
  EXPECT_DOUBLE_EQ(out.state.shared_satisfaction, 0.25);
  // Then one interaction of the robot: here Cooperate.
  EXPECT_EQ(out.decisions.size(), 4u);
  EXPECT_EQ(out.decisions[3].interaction, "Cooperate");
}

TEST_F(SeedTableFixture, BestSatisfactionChoosesTheMostSatisfiedNeighbour) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const Outcome out = decide({neighbour(1, {3, 0}, 0.6), neighbour(2, {2, 1}, 0.9)}, {}, seed);
    const agents::DecisionRecord* d = out.find("Cooperate");
    ASSERT_NE(d, nullptr);
    EXPECT_EQ(d->targets, std::vector<std::uint32_t>{2});
  }
}

TEST_F(SeedTableFixture, TheCooperateCellsDistanceLimitIsFiveMetres) {
  EXPECT_TRUE(decide({neighbour(1, {5.0, 0}, kBetter)}).performed("Cooperate"));
  EXPECT_FALSE(decide({neighbour(1, {5.01, 0}, kBetter)}).performed("Cooperate"));
}

TEST_F(SeedTableFixture, NoCooperationWithOnesOwnFollower) {
  EXPECT_FALSE(decide({neighbour(1, {3, 0}, kBetter, /*leader=*/0)}).performed("Cooperate"));
  // A neighbour following someone else is fine.
  EXPECT_TRUE(decide({neighbour(1, {3, 0}, kBetter, /*leader=*/2)}).performed("Cooperate"));
}

TEST_F(SeedTableFixture, NoCooperationWhileCooperating) {
  agents::StrategyState busy;
  busy.waypoint = Vector2d(6, 6);
  busy.waypoint_from = 2;
  busy.waypoint_since = now - 1.0;
  const Outcome out = decide({neighbour(1, {3, 0}, kBetter)}, busy);
  EXPECT_FALSE(out.performed("Cooperate"));
  EXPECT_FALSE(out.performed("EndCooperation"));
  EXPECT_DOUBLE_EQ(out.state.waypoint->x(), 6.0);
}

TEST_F(SeedTableFixture, CooperationEndsWhenReachedOrTimedOut) {
  agents::StrategyState busy;
  busy.waypoint = Vector2d(0.4, 0.0);  // within the 0.5 m waypoint tolerance
  busy.waypoint_from = 1;
  busy.waypoint_since = now - 1.0;
  Outcome out = decide({}, busy);
  EXPECT_TRUE(out.performed("EndCooperation"));
  EXPECT_FALSE(out.state.waypoint);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].kind, "cooperation_end");
  EXPECT_EQ(out.events[0].detail, "reached");
  EXPECT_EQ(out.events[0].other, 1);

  busy.waypoint = Vector2d(6, 6);
  busy.waypoint_since = now - 10.0;  // the default timeout
  out = decide({}, busy);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].detail, "timeout");
  busy.waypoint_since = now - 9.9;
  EXPECT_FALSE(decide({}, busy).performed("EndCooperation"));
}

TEST_F(StrategyFixture, AFollowerFollowsItsConfiguredLeaderAndDoesNotCooperate) {
  configured_leader = 2;
  const Outcome out = decide({neighbour(1, {1, 0}, kBetter), neighbour(2, {4, 0}, 0.1)});
  EXPECT_FALSE(out.performed("Cooperate"));
  const agents::DecisionRecord* d = out.find("FollowLeader");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->targets, std::vector<std::uint32_t>{2});  // not the closer robot 1
  EXPECT_EQ(out.state.leader, 2u);
  // Without hearing from its leader it follows nobody.
  EXPECT_FALSE(decide({neighbour(1, {1, 0}, kBetter)}).performed("FollowLeader"));
}

TEST_F(StrategyFixture, LocalLeaderRuleFollowsTheClosestRobotNotFollowingIt) {
  follow_nearest = true;
  Outcome out = decide({neighbour(1, {2, 0}, 0.5), neighbour(2, {0, 1}, 0.5)});
  EXPECT_EQ(out.state.leader, 2u);  // BEST:closeness
  // The closest one follows this robot: the next closest is chosen, no two-robot cycle.
  out = decide({neighbour(1, {2, 0}, 0.5), neighbour(2, {0, 1}, 0.5, /*leader=*/0)});
  EXPECT_EQ(out.state.leader, 1u);
}

TEST_F(StrategyFixture, StopAtGoalHoldsAndNothingElseHappens) {
  at = {7.95, 0.0};  // within the 0.1 m goal tolerance
  Outcome out = decide({neighbour(1, {6, 0}, kBetter)});
  EXPECT_TRUE(out.performed("StopAtGoal"));
  EXPECT_TRUE(out.state.holding);
  EXPECT_FALSE(out.performed("Cooperate"));
  // Once holding, StopAtGoal is not performed again.
  out = decide({neighbour(1, {6, 0}, kBetter)}, out.state);
  EXPECT_FALSE(out.performed("StopAtGoal"));
  EXPECT_FALSE(out.performed("Cooperate"));
}

TEST_F(StrategyFixture, SaveEnergyWhenTheBatteryIsLowOnce) {
  battery_low = true;
  Outcome out = decide({});
  EXPECT_TRUE(out.performed("SaveEnergy"));
  EXPECT_EQ(out.state.cost, agents::CostMode::energy);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].kind, "energy_saving");
  out = decide({}, out.state);
  EXPECT_FALSE(out.performed("SaveEnergy"));
  // It outranks cooperation (priority 40 against 20): one interaction per tick.
  battery_low = true;
  out = decide({neighbour(1, {3, 0}, kBetter)});
  EXPECT_TRUE(out.performed("SaveEnergy"));
  EXPECT_FALSE(out.performed("Cooperate"));
}

TEST(RobotLibrary, EveryDocumentedPrimitiveExistsWithItsKind) {
  const engine::Family f = robot_family("Robot");
  for (const PrimitiveDoc& p : robot_primitives()) {
    const bool found = p.kind == "perception" ? f.find_perception(p.name) != nullptr
                       : p.kind == "reporter" ? f.find_reporter(p.name) != nullptr
                                              : f.find_action(p.name) != nullptr;
    EXPECT_TRUE(found) << p.kind << " " << p.name;
  }
  EXPECT_EQ(robot_primitives().size(), 37u);
}

}  // namespace
}  // namespace robocoop::interactions::testing
