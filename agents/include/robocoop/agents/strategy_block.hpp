#pragma once
// The Strategy block's interface (seed §5): every strategy period the robot hands it what it
// knows, and it decides the robot's objective — the goal, an intermediate objective (a
// neighbour's position, when it cooperates), which robot to follow, whether to hold still, and
// how the planner should weigh time against energy. robocoop's implementation is the IODA
// engine with the robot interaction library (interactions/); agents/ only knows this interface.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "robocoop/behaviours/communication/neighbour_table.hpp"
#include "robocoop/behaviours/pose.hpp"

namespace robocoop::agents {

enum class CostMode { time, energy };

// What the robot knows at a strategy tick.
struct StrategyInput {
  double now = 0.0;
  std::uint32_t self = 0;  // agent index
  behaviours::Pose2 estimate;
  double radius = 0.2;
  double goal_tolerance = 0.1;
  std::optional<Eigen::Vector2d> goal;
  Eigen::Vector2d start = Eigen::Vector2d::Zero();  // where the robot began (for f_A)
  std::optional<std::uint32_t> configured_leader;   // `leader: R1`
  bool follow_nearest = false;                      // `leader: nearest` (local-leader rule)
  std::span<const behaviours::NeighbourState> neighbours;
  std::span<const double> ranges;  // the last range scan, beam k at angle_min + k increment
  double range_max = 0.0;
  double scan_angle_min = 0.0;        // rad, in the robot's frame
  double scan_angle_increment = 0.0;  // rad
  double v_max = 0.5;                 // m/s, the robot's speed limit
  // The way to the goal around the obstacles the robot knows (the planner's guide,
  // behaviours/planning/guide.hpp): its next point and its length. Without it (no goal, or
  // no way computed), the straight line.
  std::optional<Eigen::Vector2d> way_next;
  std::optional<double> way_length;
  double battery_level = 1.0;  // fraction of capacity
  bool battery_low = false;
};

// A performed interaction, for the `decisions` table.
// Names are views into the strategy's program, which outlives the robot's records.
struct DecisionRecord {
  double t;
  std::string_view interaction;
  std::vector<std::uint32_t> targets;  // agent indices; empty: degenerate or update
  double priority;
  std::string_view policy;  // the cell's policy text, "UPDATE" for an update interaction
};

// What the strategy has decided; it persists from tick to tick (the block changes it).
struct StrategyState {
  // Why the robot pursues an intermediate objective: it cooperates (seed §5), or it is on its
  // way round a deadlock (to the right of its way, or back from a neighbour it gives way to).
  enum class Detour { cooperation, sidestep, give_way };
  std::optional<Eigen::Vector2d> waypoint;     // intermediate objective
  std::optional<std::uint32_t> waypoint_from;  // the neighbour it was about, if one
  double waypoint_since = 0.0;
  Detour waypoint_kind = Detour::cooperation;
  // Progress toward the goal (stall detection): the nearest the robot has come to it, and when
  // it last came that much nearer; and whether a deadlock it resolves is not yet behind it.
  double nearest = std::numeric_limits<double>::infinity();
  double nearest_since = 0.0;
  bool deadlocked = false;
  std::optional<std::uint32_t> leader;  // the robot followed now
  bool holding = false;                 // goal reached: stay still
  CostMode cost = CostMode::time;
  double satisfaction = 1.0;  // f_S, as last computed
  double fulfilment = 0.0;    // f_A, as last computed
  // What the Communication block broadcasts of them (neighbours see these).
  double shared_satisfaction = 1.0;
  double shared_fulfilment = 0.0;
};

// Something the strategy noticed that the recorder should keep (`events` table).
struct StrategyEvent {
  std::string kind;  // cooperation_start, cooperation_end, energy_saving, deadlock_detected, deadlock_resolved
  int other = -1;
  std::string detail;
};

class StrategyBlock {
 public:
  virtual ~StrategyBlock() = default;
  // One strategy tick: updates `state`, appends what it did to `decisions` and `events`.
  virtual void tick(const StrategyInput& in, StrategyState& state,
                    std::vector<DecisionRecord>& decisions, std::vector<StrategyEvent>& events) = 0;
};

}  // namespace robocoop::agents
