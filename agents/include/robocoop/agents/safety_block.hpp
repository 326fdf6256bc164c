#pragma once
// The robot's Safety block (docs/safety.md): between Tracking and Actuator feedback, it hands
// the barrier filter (behaviours/safety/barrier_filter.hpp) what the robot knows now — its
// estimate, its neighbours as heard, brought forward to now with how far off they may be, the
// neighbours gone silent as discs that grow with their silence, the obstacles known or sensed,
// the walls — and passes on the filtered command. It keeps what the filter needs from period to
// period: the silent neighbours, and whether it was stopping (to say so once).
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "robocoop/agents/robot_config.hpp"
#include "robocoop/behaviours/communication/neighbour_table.hpp"
#include "robocoop/behaviours/safety/barrier_filter.hpp"

namespace robocoop::agents {

class SafetyBlock {
 public:
  SafetyBlock(const RobotConfig& config, double control_dt);

  // A neighbour the robot's table forgot (no message for longer than its timeout): kept as a
  // disc that grows at the neighbour's possible speed for `memory` seconds more.
  void lost(const behaviours::NeighbourState& last);

  struct Inputs {
    double now = 0.0;
    behaviours::Pose2 estimate;
    double position_error = 0.0;  // m
    behaviours::Twist nominal;
    behaviours::Twist previous;
    std::span<const behaviours::NeighbourState> neighbours;
    std::span<const behaviours::Obstacle> obstacles;
  };
  struct Outcome {
    behaviours::Twist command;
    bool stop_began = false;  // it found nothing but a stop, after a period it had not
    std::string detail;       // for the event: what made it stop
    int other = -1;           // the neighbour's agent index, if one did
  };
  Outcome filter(const Inputs& in);

  bool enabled() const { return config_.safety.method == SafetyMethod::barrier; }
  std::uint64_t interventions() const { return interventions_; }

 private:
  struct Silent {
    behaviours::NeighbourState last;
  };

  RobotConfig config_;
  double control_dt_;
  std::vector<Silent> silent_;
  std::vector<behaviours::SafetyNeighbour> near_;
  bool stopping_ = false;
  std::uint64_t interventions_ = 0;
};

}  // namespace robocoop::agents
