#pragma once
// A Robot agent: the block pipeline of the seed's Fig. 1, run on one robot from what its body
// reports through RobotIO, and nothing else. Per control period:
//   Localisation -> Communication (receive) -> Perception -> Strategy (every strategy period)
//   -> Path planning -> Tracking -> Safety -> Actuator feedback -> body, then Communication
//   (send).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "robocoop/agents/flatness_navigator.hpp"
#include "robocoop/agents/robot_config.hpp"
#include "robocoop/agents/safety_block.hpp"
#include "robocoop/agents/strategy_block.hpp"
#include "robocoop/behaviours/communication/neighbour_table.hpp"
#include "robocoop/behaviours/planning/reactive_planner.hpp"
#include "robocoop/behaviours/tracking/sliding_mode.hpp"
#include "robocoop/environment/robot_io.hpp"

namespace robocoop::agents {

// Something the robot noticed that the recorder should keep (`events` table).
struct AgentEvent {
  double t;
  std::string kind;
  int other = -1;  // agent index this is about, if any
  std::string detail;
};

// What the robot's blocks produced at the last control period, for recording.
struct RobotTelemetry {
  bool has_estimate = false;
  behaviours::Pose2 estimate;
  bool has_reference = false;
  behaviours::Reference reference;
  behaviours::Twist command;
  bool holding = false;  // the Strategy block judged the goal reached and holds still
};

class Robot {
 public:
  // Without a strategy block the robot's objective is simply its goal (held once reached) or
  // its configured leader.
  Robot(std::uint32_t index, const RobotConfig& config, const RobotTask& task,
        const RobotTiming& timing, std::unique_ptr<StrategyBlock> strategy = nullptr);

  // One control period: read the body, run the blocks that are due, command the body.
  void control(environment::RobotIO& io);

  std::uint32_t index() const { return index_; }
  const RobotConfig& config() const { return config_; }
  const RobotTask& task() const { return task_; }
  const RobotTelemetry& telemetry() const { return telemetry_; }
  const StrategyState& strategy() const { return strategy_state_; }
  double battery_level() const { return battery_.level(); }
  const PlannerStats& planner_stats() const { return planner_stats_; }
  // Control periods in which the Safety block changed the tracker's command.
  std::uint64_t safety_interventions() const { return safety_.interventions(); }
  bool safety_enabled() const { return safety_.enabled(); }
  // What it knows of its neighbours: their last broadcasts.
  const behaviours::NeighbourTable& neighbours() const { return neighbours_; }
  // The section the flatness planner has the robot execute now (invalid for other planners).
  const behaviours::Section& executing_section() const;

  // Events since the last call to take_events().
  std::vector<AgentEvent> take_events() { return std::exchange(events_, {}); }
  bool has_events() const { return !events_.empty(); }
  // The decisions since the last clear_decisions() (kept, so its memory is reused).
  const std::vector<DecisionRecord>& decisions() const { return decisions_; }
  void clear_decisions() { decisions_.clear(); }
  bool has_decisions() const { return !decisions_.empty(); }

 private:
  bool localise(const environment::Measurements& m);
  bool localise_on_landmark(const environment::Measurements& m);
  // What to do without a usable pose estimate: seek fixes (mono-landmark), else brake.
  behaviours::Twist unlocalised(const environment::Measurements& m);
  void receive(const environment::Measurements& m);
  void keep_section(const environment::SwarmMessage& msg);
  void perceive(const environment::Measurements& m);
  // Without a known map: the obstacles from the scan (Perception, docs/perception.md).
  void perceive_obstacles(const environment::Measurements& m);
  void decide(double now);
  bool plan(double now);
  behaviours::Twist track();
  // The Safety block's command for what the tracker wants (docs/safety.md).
  behaviours::Twist make_safe(const behaviours::Twist& wanted, double now);
  // The position error of the estimate (m, about two standard deviations where the
  // localiser knows it; 0 for ground truth and dead reckoning).
  double position_error() const;
  behaviours::Twist actuate(const behaviours::Twist& wanted) const;
  void send(environment::RobotIO& io, double now);
  // How far from this robot a neighbour's last reported position may be and still matter to
  // the planner, `age` seconds after that report.
  double reach(const behaviours::NeighbourState& n, double age) const;

  std::uint32_t index_;
  RobotConfig config_;
  RobotTask task_;
  RobotTiming timing_;

  behaviours::ReactivePlanner reactive_;
  behaviours::SlidingModeTracker sliding_mode_;
  SafetyBlock safety_;
  std::optional<behaviours::Pose2> dead_reckoning_;        // `localisation: odometry`
  std::optional<behaviours::Twist> last_odometry_;         // its last reading
  std::optional<behaviours::MonoLandmarkLocaliser> mono_;  // `localisation: mono-landmark`
  std::optional<behaviours::LandmarkSeek> seek_;           // ... until its estimate settles
  std::optional<behaviours::EkfBearingLocaliser> ekf_;     // `localisation: ekf-bearing`
  bool settled_ = false;        // its position std has come down to settle_std
  bool ready_ = false;          // ... and the robot has since come to rest: the blocks take over
  behaviours::Twist realised_;  // the wheels' input over the last period (odometry)
  behaviours::Twist last_wheels_;
  behaviours::Twist motion_;  // over the last period, from the pose estimates (when broadcasting)
  behaviours::Pose2 last_estimate_;
  double last_time_ = 0.0;
  bool has_last_estimate_ = false;
  bool on_slot_ = false;  // a follower tracking its slot itself, not the field's pursuit of it
  behaviours::NeighbourTable neighbours_;
  std::vector<Eigen::Vector2d> obstacle_points_;  // from the last scan, world frame
  std::vector<Eigen::Vector2d> free_points_;      // the same without those on neighbours
  std::vector<behaviours::Disc> neighbour_discs_;
  std::vector<std::uint32_t> nearby_;  // ids of the neighbours that may matter, see receive()
  std::optional<FlatnessNavigator> navigator_;   // flatness planner (not for followers)
  std::vector<NeighbourSection> sections_;       // neighbours' intuitive sections, as received
  std::vector<behaviours::Obstacle> obstacles_;  // detected with the last scan
  std::vector<double> masked_ranges_;            // the last scan without neighbours' returns
  std::vector<FlatnessNavigator::Notice> notices_;
  PlannerStats planner_stats_;

  std::unique_ptr<StrategyBlock> strategy_;
  StrategyState strategy_state_;
  std::vector<DecisionRecord> decisions_;
  std::vector<StrategyEvent> strategy_events_;
  behaviours::EnergyMeter energy_;
  behaviours::Battery battery_;
  Eigen::Vector2d start_ = Eigen::Vector2d::Zero();
  std::vector<double> last_ranges_;
  double range_max_ = 0.0;
  double scan_angle_min_ = 0.0, scan_angle_increment_ = 0.0;  // the last scan's layout
  CostMode applied_cost_ = CostMode::time;

  RobotTelemetry telemetry_;
  std::vector<AgentEvent> events_;

  bool started_ = false;
  double next_strategy_ = 0.0;
  double next_broadcast_ = 0.0;
  double next_expiry_ = 0.0;
};

}  // namespace robocoop::agents
