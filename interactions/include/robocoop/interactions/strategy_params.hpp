#pragma once
// The parameters of the robot interaction library (a scenario family's `strategy:` section).
#include "robocoop/behaviours/strategy/cooperation.hpp"
#include "robocoop/behaviours/strategy/satisfaction.hpp"

namespace robocoop::interactions {

struct StrategyParams {
  behaviours::CooperationThresholds thresholds;  // Threshold_S, Threshold_A (>= 0)
  behaviours::SatisfactionParams satisfaction;   // congestion radius
  double cooperation_timeout = 10.0;  // s, an intermediate objective is given up after this
  double waypoint_tolerance = 0.5;    // m, an intermediate objective is reached within this
  // Stalled (docs/strategy.md): no nearer to the goal by stall_speed v_max stall_window within
  // the last stall_window seconds, away from it.
  double stall_window = 4.0;  // s
  double stall_speed = 0.1;   // share of v_max
};

}  // namespace robocoop::interactions
