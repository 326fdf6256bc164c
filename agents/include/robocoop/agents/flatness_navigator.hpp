#pragma once
// The decentralised receding-horizon planning of the seed (§2), as one robot runs it. With
// tau_k = k T_c:
//   at tau_k          the section planned for [tau_k, tau_k + T_p] becomes the one executed;
//                     the robot plans its *intuitive* section from tau_{k+1} (obstacles only,
//                     from the state the executed section will reach then) and broadcasts it;
//   at tau_k + T_c/2  with the neighbours' intuitive sections received meanwhile it detects
//                     conflicts and, if any, plans its *planned* section (collision,
//                     communication and deviation constraints); without conflicts the intuitive
//                     section is the planned one.
// A failed solve falls back to braking from the state at tau_{k+1} (event planner_fallback).
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "robocoop/agents/robot_config.hpp"
#include "robocoop/behaviours/planning/flatness_planner.hpp"
#include "robocoop/environment/random.hpp"

namespace robocoop::agents {

// A neighbour's intuitive section as received, with what the planner needs of it.
struct NeighbourSection {
  std::uint32_t id = 0;
  double radius = 0.2;
  behaviours::Section section;
};

struct PlannerStats {
  std::uint64_t solves = 0;
  std::uint64_t failures = 0;
  std::vector<double> solve_ms;  // wall-clock time of each solve
};

class FlatnessNavigator {
 public:
  FlatnessNavigator(const RobotConfig& config, const RobotTiming& timing,
                    std::vector<PlannerFault> faults = {}, std::uint64_t fault_seed = 0);

  struct Inputs {
    double now = 0.0;
    behaviours::Pose2 estimate;
    std::optional<Eigen::Vector2d> objective;  // the goal, or the strategy's intermediate one
    std::optional<double> goal_heading;        // rad: the final section ends facing it
    behaviours::PlannerCost cost = behaviours::PlannerCost::time;
    behaviours::MotionLimits limits;
    std::span<const behaviours::Obstacle> obstacles;
    std::span<const NeighbourSection> neighbours;
  };
  struct Notice {
    std::string kind;  // planner_fallback
    std::string detail;
  };

  // One control period: plans when due, and returns the reference for now.
  behaviours::Reference step(const Inputs& in, std::vector<Notice>& notices, PlannerStats& stats);

  // The intuitive section of the next period (what the robot broadcasts), if any yet.
  const behaviours::Section& intuitive() const { return intuitive_; }
  const behaviours::Section& executing() const { return current_; }

 private:
  behaviours::PlanningProblem problem(const Inputs& in, double start,
                                      const behaviours::Reference& from) const;
  // The guide's aim for the section from `from`, when the planner aims around obstacles.
  std::optional<Eigen::Vector2d> aim(const Inputs& in, const behaviours::Reference& from) const;
  behaviours::Section turn_toward(const Eigen::Vector2d& way) const;
  // A unicycle turns on the spot (turn_toward); a car cannot: where a unicycle would turn
  // first, a car plans a forward section (its curvature bound makes it an arc), and brakes
  // when none is found.
  bool turns_in_place() const { return !config_.car_like; }
  // Brakes from now to rest, and announces it (the fallback).
  void brake_now(const Inputs& in);
  // Whether what the robot executes comes within reach of a neighbour's braking section.
  bool runs_into_braking(const Inputs& in) const;
  // The section executing is a final approach to `goal` that goes on past tau_{k+1}.
  bool final_toward(const Eigen::Vector2d& goal) const;
  // At `at`, closer than the separation to a neighbour that lies in the way toward `way` and
  // does not draw away: the direction across the line between them, on the way's side.
  std::optional<Eigen::Vector2d> across(const Inputs& in, const Eigen::Vector2d& at,
                                        const Eigen::Vector2d& way) const;
  // At rest where no section was found: the heading of a way out whose first stretch keeps
  // clear of the obstacles, the walls and the neighbours (no closer to any than it is now), the
  // `nth` of them by how far they turn from `way`, to the right first (every robot breaks a
  // symmetric jam the same way). Without one, the heading that keeps the most room.
  double free_heading(const Inputs& in, const Eigen::Vector2d& at, const Eigen::Vector2d& way, int nth) const;
  // At `at`, within the clearance of an obstacle and facing it: the direction to turn to.
  std::optional<Eigen::Vector2d> way_out(const Inputs& in, const Eigen::Vector2d& at,
                                         const Eigen::Vector2d& way) const;
  behaviours::PlanOutcome solve(const behaviours::PlanningProblem& p,
                                const behaviours::Section* warm, PlannerStats& stats);
  // Whether an injected fault fails the solve of the section starting at `start`.
  bool injected_failure(double start);

  RobotConfig config_;
  RobotTiming timing_;
  behaviours::FlatnessPlanner planner_;
  std::vector<PlannerFault> faults_;
  environment::Rng fault_rng_;
  bool started_ = false;
  double next_start_ = 0.0;     // tau_{k+1}: the start of the section being prepared
  double plan_at_ = 0.0;        // tau_k + T_c / 2: when the planned step runs
  bool planned_ = false;        // the planned step of this period is done
  bool braking_ = false;        // braking since a fallback in this period
  behaviours::Reference from_;  // the state at next_start_
  behaviours::Section current_;
  behaviours::Section intuitive_;
  behaviours::Section next_;
  std::vector<behaviours::PlannedNeighbour> conflicts_;
  std::optional<Eigen::Vector2d> aim_;  // of the section being prepared
  // Steps at rest in a row that found no section (a jam, a tight spot): each turns the robot to
  // another way out before it plans again (free_heading), instead of braking where it is for good.
  int stuck_ = 0;
  int held_ = 0;  // periods running the robot has been held back behind its reference (step())
  std::optional<Eigen::Vector2d> last_estimate_;  // where the robot was at the last boundary
  bool recover_ = false;  // the planned step failed at rest: turn to a way out next period
};

}  // namespace robocoop::agents
