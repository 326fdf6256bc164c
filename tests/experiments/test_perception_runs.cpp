// Perception in whole runs: with `world.map: unknown` the robots know only the obstacles their
// range scans show them (clusters turned into circles and segments), and drive by those.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "run_test_support.hpp"

namespace robocoop::experiments {
namespace {

using run_support::Outcome;

TEST(PerceptionRuns, UnknownMapIsCrossedOnWhatTheScansShow) {
  const Outcome o = run_support::run_shipped("unknown-map.yaml");
  EXPECT_EQ(o.metric("goals_reached"), 4.0);
  EXPECT_EQ(o.metric("collisions_robot"), 0.0);
  EXPECT_EQ(o.metric("collisions_obstacle"), 0.0);
  EXPECT_GT(o.metric("min_clearance_m"), 0.0);
}

TEST(PerceptionRuns, WithoutTheMapASparseScanIsAllTheRobotsHave) {
  // Eight beams miss most of the posts: without the map the planner runs the robots into them
  // (the safety layer, which would see what the scan sees, is off here); with it (the file's
  // obstacles, exact) the same sensor is enough.
  const std::vector<std::string> sparse = {"families.Robot.sensors.range.beams=8", "duration=30",
                                           "families.Robot.safety.method=none"};
  const Outcome blind = run_support::run_shipped("unknown-map.yaml", sparse);
  EXPECT_GT(blind.metric("collisions_obstacle"), 0.0);
  std::vector<std::string> known = sparse;
  known.push_back("world.map=known");
  const Outcome mapped = run_support::run_shipped("unknown-map.yaml", known);
  EXPECT_EQ(mapped.metric("collisions_obstacle"), 0.0);
  EXPECT_EQ(mapped.metric("collisions_robot"), 0.0);
}

}  // namespace
}  // namespace robocoop::experiments
