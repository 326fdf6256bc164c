// The default strategy's rules for robots that make no progress (docs/strategy.md), through the
// engine: stall detection over its window, the right-hand rule's way round, giving way by the
// right of way where the right is closed, the deadlock's end with progress, and cooperation
// only when stalled, toward a free point beside the better-placed neighbour, never its own
// position. Robot I is at (0, 0) heading +x, its goal (8, 0); beam k of its scan points at
// -pi + k pi / 12.
#include <gtest/gtest.h>

#include <cmath>

#include "strategy_fixture.hpp"

namespace robocoop::interactions::testing {
namespace {

using Eigen::Vector2d;

// State of a robot that has come no nearer its goal for five seconds (the window is four).
agents::StrategyState stalled_for(double now, double seconds) {
  agents::StrategyState s;
  s.nearest = 8.0;
  s.nearest_since = now - seconds;
  return s;
}

class Deadlocks : public StrategyFixture {
 protected:
  Deadlocks() { scan.assign(24, 3.0); }  // nothing in sight
  // A scan with the right half closed (beams at -pi .. 0, the robot's right) at `range`.
  void close_the_right(double range) {
    for (std::size_t k = 1; k < 12; ++k) scan[k] = range;
  }
};

TEST_F(Deadlocks, StallingTakesItsWindowWithoutProgress) {
  const behaviours::NeighbourState ahead = neighbour(1, {0.9, 0.0}, 0.25);
  // The first tick remembers how near it is.
  Outcome out = decide({ahead});
  EXPECT_DOUBLE_EQ(out.state.nearest, 8.0);
  EXPECT_DOUBLE_EQ(out.state.nearest_since, now);
  EXPECT_FALSE(out.performed("Sidestep"));
  // No progress for 3.9 s: not yet stalled; for 4 s: stalled, and with a neighbour in the way,
  // it takes the way round.
  now += 3.9;
  out = decide({ahead}, out.state);
  EXPECT_FALSE(out.performed("Sidestep"));
  now += 0.1;
  out = decide({ahead}, out.state);
  EXPECT_TRUE(out.performed("Sidestep"));
  // Progress restarts the window: 0.2 m nearer (0.1 v_max over 4 s) is progress, less is not.
  agents::StrategyState s = stalled_for(now, 5.0);
  at = {0.19, 0.0};
  EXPECT_TRUE(decide({neighbour(1, {1.09, 0.0}, 0.25)}, s).performed("Sidestep"));
  at = {0.21, 0.0};
  out = decide({neighbour(1, {1.11, 0.0}, 0.25)}, s);
  EXPECT_FALSE(out.performed("Sidestep"));
  EXPECT_DOUBLE_EQ(out.state.nearest_since, now);
}

TEST_F(Deadlocks, StalledWithANeighbourInTheWayItSidestepsToTheRight) {
  const Outcome out = decide({neighbour(1, {0.9, 0.0}, 0.25)}, stalled_for(now, 5.0));
  ASSERT_TRUE(out.performed("Sidestep"));
  ASSERT_TRUE(out.state.waypoint);
  // Two radii and 0.3 m straight to the right of the way to the goal.
  EXPECT_NEAR(out.state.waypoint->x(), 0.0, 1e-9);
  EXPECT_NEAR(out.state.waypoint->y(), -0.7, 1e-9);
  EXPECT_EQ(out.state.waypoint_kind, agents::StrategyState::Detour::sidestep);
  EXPECT_TRUE(out.state.deadlocked);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].kind, "deadlock_detected");
  // Stalled with nothing in the way (the neighbour behind it): no way round.
  EXPECT_FALSE(
      decide({neighbour(1, {-1.0, 0.0}, 0.25)}, stalled_for(now, 5.0)).performed("Sidestep"));
  // An obstacle in the scan ahead blocks it as well as a neighbour.
  scan[12] = 0.7;  // straight ahead, within three radii beyond its own
  EXPECT_TRUE(decide({}, stalled_for(now, 5.0)).performed("Sidestep"));
}

// The goal behind a wall: the way round it (the planner's guide) starts toward +y. Progress is
// measured along that way, so a robot going round the wall, its straight-line distance to the
// goal growing, is not stalled; straight-line only, the same motion would be a stall.
TEST_F(Deadlocks, GoingRoundAWallIsProgressAlongTheWay) {
  const behaviours::NeighbourState beside = neighbour(1, {0.9, 0.5}, 0.25);  // toward the goal's line
  way_next = Vector2d(0, 2);
  way_length = 10.5;
  Outcome out = decide({beside});
  EXPECT_DOUBLE_EQ(out.state.nearest, 10.5);
  now += 5.0;
  at = {0.0, 0.5};  // 0.5 m up the way, further from the goal in a straight line
  way_length = 10.0;
  out = decide({beside}, out.state);
  EXPECT_FALSE(out.performed("Sidestep"));
  EXPECT_DOUBLE_EQ(out.state.nearest, 10.0);
  EXPECT_DOUBLE_EQ(out.state.nearest_since, now);
  // Without the way, the same run is a stall with something in the way.
  way_next.reset();
  way_length.reset();
  at = {0.0, 0.0};
  now -= 5.0;
  out = decide({beside});
  now += 5.0;
  at = {0.0, 0.5};
  EXPECT_TRUE(decide({beside}, out.state).performed("Sidestep"));
}

// What is in the way, and the way round it, follow the way, not the straight line to the goal:
// with the way toward +y, a neighbour at +x is not in it, and one at +y is, the way round it to
// its right, at +x.
TEST_F(Deadlocks, TheWayRoundIsToTheRightOfTheWayNotOfTheGoalLine) {
  way_next = Vector2d(0, 2);
  way_length = 10.0;
  agents::StrategyState s = stalled_for(now, 5.0);
  s.nearest = 10.0;
  EXPECT_FALSE(decide({neighbour(1, {0.9, 0.0}, 0.25)}, s).performed("Sidestep"));
  const Outcome out = decide({neighbour(1, {0.0, 0.9}, 0.25)}, s);
  ASSERT_TRUE(out.performed("Sidestep"));
  ASSERT_TRUE(out.state.waypoint);
  EXPECT_NEAR(out.state.waypoint->x(), 0.7, 1e-9);
  EXPECT_NEAR(out.state.waypoint->y(), 0.0, 1e-9);
}

TEST_F(Deadlocks, WithTheRightClosedTheOneWithoutTheRightOfWayGivesWay) {
  close_the_right(0.3);
  behaviours::NeighbourState j = neighbour(1, {0.9, 0.0}, 0.25);
  j.fulfilment = 0.5;  // nearer its goal than I (0): J goes first
  Outcome out = decide({j}, stalled_for(now, 5.0));
  EXPECT_FALSE(out.performed("Sidestep"));
  const agents::DecisionRecord* d = out.find("GiveWay");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->targets, std::vector<std::uint32_t>{1});
  ASSERT_TRUE(out.state.waypoint);
  // Back from J: 2 (0.2 + 0.2) + 0.5 = 1.3 m behind I.
  EXPECT_NEAR(out.state.waypoint->x(), -1.3, 1e-9);
  EXPECT_NEAR(out.state.waypoint->y(), 0.0, 1e-9);
  EXPECT_EQ(out.state.waypoint_kind, agents::StrategyState::Detour::give_way);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].kind, "deadlock_detected");
  EXPECT_EQ(out.events[0].other, 1);
  // With the right of way itself (J further from its goal), I does not give way: it waits for J.
  j.fulfilment = 0.0;  // as far along as I: the lower id (I is agent 0) goes first
  out = decide({j}, stalled_for(now, 5.0));
  EXPECT_FALSE(out.performed("GiveWay"));
  EXPECT_FALSE(out.state.waypoint);
}

TEST_F(Deadlocks, ProgressAfterTheWayRoundEndsTheDeadlock) {
  agents::StrategyState s = stalled_for(now, 1.0);
  s.deadlocked = true;
  at = {0.5, 0.0};  // 0.5 m nearer than it was
  const Outcome out = decide({}, s);
  EXPECT_FALSE(out.state.deadlocked);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].kind, "deadlock_resolved");
  // The way round ends without a cooperation event.
  s = {};
  s.waypoint = Vector2d(0.1, -0.1);  // reached, within the radius
  s.waypoint_kind = agents::StrategyState::Detour::sidestep;
  s.waypoint_since = now - 1.0;
  at = {0.0, 0.0};
  const Outcome ended = decide({}, s);
  EXPECT_TRUE(ended.performed("EndCooperation"));
  EXPECT_FALSE(ended.state.waypoint);
  EXPECT_TRUE(ended.events.empty());
}

TEST_F(Deadlocks, CooperationOnlyWhenStalledAndToAFreePointBesideTheNeighbour) {
  // A more satisfied neighbour ahead, 3 m away (not in the way): the seed's table would send I
  // to J's own position at once.
  const behaviours::NeighbourState j = neighbour(1, {3.0, 0.0}, 0.75);
  EXPECT_FALSE(decide({j}).performed("Cooperate"));
  const Outcome out = decide({j}, stalled_for(now, 5.0));
  const agents::DecisionRecord* d = out.find("Cooperate");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->targets, std::vector<std::uint32_t>{1});
  ASSERT_TRUE(out.state.waypoint);
  // Beside J, both radii and 0.3 m from its centre, on its far side (the best f_A): never J's
  // position.
  EXPECT_NEAR((*out.state.waypoint - Vector2d(3.0, 0.0)).norm(), 0.7, 1e-9);
  EXPECT_NEAR(out.state.waypoint->x(), 3.7, 1e-9);
  ASSERT_EQ(out.events.size(), 1u);
  EXPECT_EQ(out.events[0].kind, "cooperation_start");
  // With the scan showing a wall 2 m out all round, no point beside J is free: no cooperation.
  scan.assign(24, 2.0);
  const Outcome walled = decide({j}, stalled_for(now, 5.0));
  EXPECT_FALSE(walled.performed("Cooperate"));
  EXPECT_FALSE(walled.state.waypoint);
}

}  // namespace
}  // namespace robocoop::interactions::testing
