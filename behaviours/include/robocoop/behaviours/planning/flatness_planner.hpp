#pragma once
// The flatness planner (`planner: { method: flatness-bspline }`; seed §2, after Defoort,
// Kokosy, Floquet, Perruquetti): every update period T_c a robot plans the section
// [tau, tau + T_p] of its flat output as a clamped B-spline, by a nonlinear program solved with
// NLopt's SLSQP with analytic gradients: continuity of position, heading and inputs at tau
// (equalities); at `samples` points |v| <= v_max, |w| <= w_max, |v'| <= a_max, |w'| <= dw_max,
// clearance from every obstacle and wall >= radius + safety margin, for a car-like robot
// |curvature| <= kappa_max, and, in the planned step,
// separation from the conflicting neighbours' intuitive sections >= d_sec + margin, distance
// to the neighbours to stay connected with <= R_com - margin, deviation from the robot's own
// intuitive section <= max_deviation (inequalities). Cost: progress toward the goal (or a point
// along it) for `time`, the integral of v^2 + c w^2 for `energy` (with a little progress, or
// standing still would be best), or a mix. Near the goal, a final section of free duration ends
// at rest on it. docs/planning.md gives the formulas.
#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "robocoop/behaviours/geometry/shapes.hpp"
#include "robocoop/behaviours/limits.hpp"
#include "robocoop/behaviours/planning/obstacle.hpp"
#include "robocoop/behaviours/planning/section.hpp"

namespace robocoop::behaviours {

enum class PlannerCost { time, energy, mixed };

struct FlatnessPlannerParams {
  int control_points = 8;      // per axis
  int degree = 3;
  int samples = 14;            // constraint samples over the horizon
  double safety_margin = 0.1;  // m, added to clearances
  double max_deviation = 0.5;  // m, planned from own intuitive section (epsilon_def)
  double neighbour_margin = 0.1;  // m, epsilon_s on separation and on the radio range
  double lookahead = 1.5;         // the time cost aims at lookahead T_p v_max along the goal line
  double final_distance = 0.5;    // m, d_ls: the final approach starts within d_ls + T_c v_max
  double energy_turn_weight = 0.1;  // c in the integral of v^2 + c w^2
  double mix = 0.5;                 // `mixed`: share of the energy term
  // Weight of the integral of |z''|^2, so that solutions are unique; it also conditions the
  // program: at 5e-3 the planned step takes fewer and slightly cheaper evaluations than at 1e-3
  // (median 28 -> 24; docs/PERFORMANCE.md, 0.9.0).
  double smoothness = 5e-3;
  int max_evaluations = 150;    // per solver run
  // Over all the starts and refinement rounds of one plan: what bounds a plan's cost when the
  // solver struggles (a crowd, an infeasible start).
  int evaluation_budget = 450;
  double max_solve_time = 0.0;  // s; 0: none (a time cap makes results depend on the machine)
  double tolerance = 1e-3;      // on the normalised constraints
  // At the samples the rate limits are tightened by this share, so that between samples the
  // solution stays within the true limits (checked at ten times the samples).
  double sample_margin = 0.03;
  // The turn-rate and acceleration rows are in the solver's program at every rate_every-th
  // constraint sample only (1: at all); the speed row at all (clearances are screened, see
  // SectionProgram). Where a solution breaks a limit between them (checked at ten times the
  // samples) the point is added with all its rows. Fewer rows make each SLSQP iteration
  // cheaper, and fewer binding rate rows make its subproblems less often inconsistent: the
  // planned step's evaluations at p99 fell from 188 to 68 (docs/PERFORMANCE.md, 0.9.0).
  int rate_every = 3;
  // The robot's side of the planner (agents/flatness_navigator): aim along the way around the
  // sensed obstacles (guide.hpp) rather than along the goal line; and, at rest, turn in place
  // first when the way on is more than this off the heading (rad).
  bool aim_around_obstacles = true;
  double turn_in_place = 1.0;
  // In the planned step (a conflict with a neighbour), the aim turned this much clockwise
  // about the start: everybody keeps to the right (rad; 0: the seed's planner).
  double keep_right = 0.6;
};

// A neighbour's section as received, and which constraints it brings.
struct PlannedNeighbour {
  Section trajectory;
  double radius = 0.2;
  bool avoid = false;         // collision conflict: keep separated
  bool stay_connected = false;  // communication conflict: stay within radio range
};

struct PlanningProblem {
  double start = 0.0;    // tau
  double horizon = 2.0;  // T_p
  double update_period = 0.5;  // T_c
  Reference from;        // the state at tau (continuity)
  std::optional<Eigen::Vector2d> goal;
  std::optional<double> goal_heading;  // rad: the final section ends facing it
  // Where the time cost aims; by default the point lookahead T_p v_max along the line to the
  // goal (seed §2), the guide's point along the way around the obstacles when given.
  std::optional<Eigen::Vector2d> aim;
  double radius = 0.2;
  MotionLimits limits;
  double comm_range = 10.0;
  std::span<const Obstacle> obstacles;
  std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> bounds;  // walls: min, max corners
  std::span<const PlannedNeighbour> neighbours;
  const Section* intuitive = nullptr;  // the robot's own, for the deviation constraint
  // The separation from the neighbours as a cost (a penalty on what is missing of it) rather
  // than as rows: the planned step's last try, where the rows have no solution within the
  // limits (FlatnessNavigator; the safety layer keeps the robots apart).
  bool soft_separation = false;
  PlannerCost cost = PlannerCost::time;
  // A car-like robot's curvature bound kappa_max (1/m, models/car_like.hpp): at the samples
  // |z' x z''| <= kappa_max |z'|^3, and from rest it sets off straight. None: a unicycle.
  std::optional<double> max_curvature;
};

struct PlanOutcome {
  Section section;
  bool solved = false;
  bool converged = false;  // the solver met its tolerances (rather than gave up, or hit a cap)
  double cost = 0.0;
  bool final_approach = false;
  int evaluations = 0;
  double max_violation = 0.0;  // of the normalised constraints, checked densely after solving
  std::string failure;         // why it did not solve
};

class SectionProgram;

class FlatnessPlanner {
 public:
  explicit FlatnessPlanner(const FlatnessPlannerParams& params);

  // Plans the section starting at problem.start; `warm` (e.g. the previous section) seeds it.
  PlanOutcome plan(const PlanningProblem& problem, const Section* warm = nullptr) const;

  // Whether the final approach applies: the goal within d_ls + T_c v_max of the start.
  bool final_approach(const PlanningProblem& problem) const;

  const FlatnessPlannerParams& params() const { return params_; }

 private:
  // Solves from x (left at the solver's last point), adding samples where the limits break.
  // With `feasibility`, no cost: the first point SLSQP finds that keeps every row.
  PlanOutcome solve(SectionProgram& program, std::vector<double>& x, int budget, bool feasibility = false) const;

  FlatnessPlannerParams params_;
  BSplineBasis basis_;
  SampledBasis sampled_;        // the constraint samples, computed once
  SampledBasis dense_;          // 10 x more, to check solutions
  BasisSample at_start_;        // the basis at s = 0
};

// The conflicts of the decentralised planner (seed §2): a possible collision when
// |z_i - z_j| <= d_sec + 2 v_max T_p, a possible loss of communication when
// |z_i - z_j| + 2 v_max T_p >= R_com.
bool collision_conflict(const Eigen::Vector2d& zi, const Eigen::Vector2d& zj, double d_sec, double v_max,
                        double horizon);
bool communication_conflict(const Eigen::Vector2d& zi, const Eigen::Vector2d& zj, double comm_range,
                            double v_max, double horizon);

}  // namespace robocoop::behaviours
