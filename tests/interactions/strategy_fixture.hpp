#pragma once
// A robot's Strategy block running a shipped strategy (the default, or the seed's table read
// literally, experiments/ioda/seed-table.*), fed by hand: the robot I and its neighbours as it
// heard of them, for decision tests through the engine.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "robocoop/experiments/scenario.hpp"
#include "robocoop/interactions/ioda_strategy.hpp"

namespace robocoop::interactions::testing {

// Thresholds chosen exactly representable, so that "at the threshold" is exact: Threshold_S
// 0.25, Threshold_A 0.125; a congestion radius of 0.5 m, so that neighbours 0.5 m away or more
// do not crowd the robot and its f_S is set by its scan alone.
inline const char* kTwoRobots = R"(robocoop: 1
name: strategy-fixture
families:
  Robot: { strategy: { threshold_s: 0.25, threshold_a: 0.125, congestion_radius: 0.5 } }
agents:
  - { id: I, family: Robot, pose: [0, 0, 0], goal: [8, 0] }
  - { id: J, family: Robot, pose: [3, 3, 0], goal: [9, 9] }
  - { id: K, family: Robot, pose: [-3, 3, 0], goal: [9, -9] }
)";

// The same with the seed's cooperation table as the shipped seed-table files have it.
inline const std::string kTwoRobotsSeedTable =
    std::string(kTwoRobots) + "ioda: { interactions: " ROBOCOOP_SOURCE_DIR
                              "/experiments/ioda/seed-table.interactions, matrix: " ROBOCOOP_SOURCE_DIR
                              "/experiments/ioda/seed-table.matrix }\n";

struct Outcome {
  std::vector<agents::DecisionRecord> decisions;
  std::vector<agents::StrategyEvent> events;
  agents::StrategyState state;

  bool performed(const std::string& interaction) const {
    return std::any_of(decisions.begin(), decisions.end(), [&](const agents::DecisionRecord& d) {
      return d.interaction == interaction;
    });
  }
  const agents::DecisionRecord* find(const std::string& interaction) const {
    for (const agents::DecisionRecord& d : decisions)
      if (d.interaction == interaction) return &d;
    return nullptr;
  }
};

class StrategyFixture : public ::testing::Test {
 protected:
  explicit StrategyFixture(const std::string& text = kTwoRobots)
      : sc_(experiments::load_scenario_text(text, "strategy-fixture.yaml")) {}

  // Robot I at `at` (started at `start`, goal `goal`) with satisfaction `own_satisfaction`
  // (through its scan), hearing of `neighbours`.
  behaviours::NeighbourState neighbour(std::uint32_t id, Eigen::Vector2d at, double satisfaction,
                                       std::int32_t leader = -1) const {
    behaviours::NeighbourState n;
    n.id = id;
    n.leader = leader;
    n.stamp = now;
    n.pose = {at.x(), at.y(), 0.0};
    n.radius = 0.2;
    n.satisfaction = satisfaction;
    return n;
  }

  Outcome decide(std::vector<behaviours::NeighbourState> neighbours,
                 agents::StrategyState state = {}, std::uint64_t seed = 1) {
    auto family_of = std::make_shared<std::vector<std::uint32_t>>(sc_.agents.size(), 0);
    auto rng = std::make_shared<std::uint64_t>(seed);
    IodaStrategy strategy(sc_.strategy, family_of, sc_.families[0].strategy, [rng] {
      std::uint64_t z = (*rng += 0x9e3779b97f4a7c15ULL);  // splitmix64
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      return z ^ (z >> 31);
    });
    // f_S = mean(min(r, R_c) / R_c): every beam at r gives f_S = r / R_c (unless the test
    // gives its own scan).
    const std::vector<double> ranges = scan.empty() ? std::vector<double>(24, own_satisfaction * 0.5) : scan;
    agents::StrategyInput in;
    in.now = now;
    in.self = 0;
    in.estimate = {at.x(), at.y(), 0.0};
    in.goal = goal;
    in.start = start;
    in.configured_leader = configured_leader;
    in.follow_nearest = follow_nearest;
    std::sort(neighbours.begin(), neighbours.end(),
              [](const auto& a, const auto& b) { return a.id < b.id; });
    in.neighbours = neighbours;
    in.ranges = ranges;
    in.range_max = 3.0;
    in.scan_angle_min = -M_PI;
    in.scan_angle_increment = 2.0 * M_PI / static_cast<double>(ranges.size());
    in.radius = 0.2;
    in.goal_tolerance = 0.1;
    in.v_max = 0.5;
    in.way_next = way_next;
    in.way_length = way_length;
    in.battery_low = battery_low;
    Outcome out;
    out.state = state;
    strategy.tick(in, out.state, out.decisions, out.events);
    return out;
  }

  experiments::Scenario sc_;
  double now = 10.0;
  Eigen::Vector2d at{0, 0}, start{0, 0};
  std::optional<Eigen::Vector2d> goal = Eigen::Vector2d(8, 0);
  double own_satisfaction = 0.25;
  std::optional<std::uint32_t> configured_leader;
  bool follow_nearest = false;
  bool battery_low = false;
  // The way to the goal round the known obstacles, as the robot computes it (none: straight).
  std::optional<Eigen::Vector2d> way_next;
  std::optional<double> way_length;
  // A scan of the test's own, beam k at -pi + 2 pi k / size in the robot's frame (heading 0).
  std::vector<double> scan;
};

class SeedTableFixture : public StrategyFixture {
 protected:
  SeedTableFixture() : StrategyFixture(kTwoRobotsSeedTable) {}
};

}  // namespace robocoop::interactions::testing
