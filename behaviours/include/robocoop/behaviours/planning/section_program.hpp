#pragma once
// The nonlinear program behind one planned section (used by FlatnessPlanner; public so that
// its analytic gradients can be checked against finite differences). Variables: the control
// points that continuity does not fix (P0 is the start position, P1 follows from the start
// velocity; a final section also fixes its last three on the goal, so that it ends there at
// rest with no acceleration left) and, for a final section, its duration. Every constraint is
// of the form g(x) <= 0 or h(x) = 0, normalised to be of order one. docs/planning.md has the
// formulas.
#include <Eigen/Core>
#include <array>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "robocoop/behaviours/planning/flatness_planner.hpp"

namespace robocoop::behaviours {

class SectionProgram {
 public:
  // `samples` are where the inequalities hold; `at_start` is the basis at s = 0.
  SectionProgram(const PlanningProblem& problem, const FlatnessPlannerParams& params, const BSplineBasis& basis,
                 std::span<const BasisSample> samples, const BasisSample& at_start, bool final_approach);

  int variables() const { return variables_; }
  // The rows handed to the solver: per_sample() at each sample, less those screened out (see
  // screen()) and the thinned rate rows (thinned_rates()), then the extra rows.
  int inequalities() const { return sample_rows_ + extra_rows_; }
  int equalities() const { return 1 + (goal_heading_ ? 1 : 0) + (straight_start_ ? 1 : 0); }
  int per_sample() const { return per_sample_; }  // before screening
  // Whether rows that cannot bind are screened out of the solver's program (a planned section
  // bounded around its intuitive one).
  bool screened() const { return deviation_on_points_; }
  // Whether the turn-rate and acceleration rows (w, v', w') are thinned out of the base samples:
  // kept at every FlatnessPlannerParams::rate_every-th one (the 3rd, the 6th, ...), and at every
  // sample added where a limit broke; the dense check still judges them everywhere. Not for a
  // car: its turning is its curvature rows', which need the rates beside them.
  bool thinned_rates() const { return params_.rate_every > 1 && !problem_.max_curvature; }
  bool final_approach() const { return final_; }

  // More points where the inequalities hold (where a solution broke them between samples).
  void add_samples(std::span<const BasisSample> more);

  // Initial guesses: along `warm` (a previous section, shifted in time), or straight from the
  // start toward the aim turned by `turn` radians (positive: to the left).
  std::vector<double> initial(const Section* warm, double turn = 0.0) const;
  // A guess along the start's own arc (its curvature w / v kept), slowing to rest within the
  // horizon: near a braking arc, which keeps every rate limit, so that SLSQP starts close to a
  // feasible section when the straight guesses led it nowhere.
  std::vector<double> initial_along_the_arc() const;
  std::vector<double> lower_bounds() const;
  std::vector<double> upper_bounds() const;

  // The cost, and its gradient when `grad` is not null.
  double cost(const double* x, double* grad) const;
  // The inequalities g(x) <= 0 at the samples (then the rows that are not per sample), with
  // their Jacobian (rows the constraints, row-major, `variables()` columns) when `jac` is not null.
  void inequality(const double* x, double* out, double* jac) const;
  // The continuity equality at the start (then the heading at the goal, when given, then a
  // car's straight start from rest).
  void equality(const double* x, double* out, double* jac) const;

  // Whether row `row` (0 .. per_sample() - 1) of constraint sample `sample` is in the solver's
  // program (after screening).
  bool kept(std::size_t sample, int row) const {
    return keep_[sample * static_cast<std::size_t>(per_sample_) + static_cast<std::size_t>(row)] != 0;
  }
  // Every per-sample row at one point, screened or not, with the true limits (or, when
  // `with_margin`, tightened by the sample margin as in inequality()): per_sample() values to out.
  void rows_at(const double* x, const BasisSample& at, double* out, bool with_margin = false) const;
  // The largest violation of the true limits (no sample margin) at each point of `sampling`.
  std::vector<double> violation_at(const double* x, std::span<const BasisSample> sampling) const;
  // The largest violation of everything: the inequalities at `sampling`, the extra rows, |h|.
  double worst_violation(const double* x, std::span<const BasisSample> sampling) const;
  // What that largest violation is, in words ("separation from a neighbour at 1.40 s"), for
  // the planner_fallback event.
  std::string worst_constraint(const double* x, std::span<const BasisSample> sampling) const;

  Section section(const double* x) const;
  double duration(const double* x) const;

 private:
  struct Point {
    int var = -1;  // index of its x coordinate in the variables, -1 when fixed
    Eigen::Vector2d fixed = Eigen::Vector2d::Zero();
    Eigen::Vector2d per_duration = Eigen::Vector2d::Zero();  // P1 of a final section moves with its duration
  };
  struct Curve;  // the control points and the powers of 1/T at some x
  // For a car (max_curvature), the initial guesses follow an arc it can drive: from `from`
  // along the start heading, toward `end`, within the curvature bound.
  struct Arc {
    Pose2 from;
    double curvature = 0.0;  // 1/m
    double length = 0.0;     // m
  };
  // The lower (side -1) or upper (side +1) bounds on the variables.
  std::vector<double> bounds(double side) const;
  // A final section's shortest (side -1) and longest (side +1) duration.
  double duration_bound(double side) const;
  Arc car_arc(const Eigen::Vector2d& from, const Eigen::Vector2d& end) const;
  Curve curve(const double* x) const;
  // The per-sample rows at one sample, written to out (and to jac, zeroed first, if not null).
  // `others`: the neighbours' and the intuitive section's flat outputs at the sample, when
  // known in advance (the duration is fixed); null: computed here.
  // `keep`: per_sample_ flags, a row written only where set (null: every row).
  void sample_rows(const Curve& c, const BasisSample& b, double margin, double* out, double* jac,
                   const FlatOutput* others = nullptr, const char* keep = nullptr) const;
  // Which rows of the samples from `from_sample` on are in the solver's program: those that can
  // bind within reach and the deviation bound, less the thinned rate rows of base samples.
  void screen(std::size_t from_sample);
  // For a section of fixed duration: the others' flat outputs at each constraint sample.
  void cache_others(std::size_t from_sample);
  void extra_rows(const Curve& c, double* out, double* jac) const;
  // z^(d)(s), the d-th derivative of the flat output at basis sample b (at_start_: s = 0).
  Eigen::Vector2d derivative_at(const Curve& c, const BasisSample& b, int d) const;
  // Adds g, a gradient with respect to z^(d)(s) at b, to the columns of the free control points
  // (not the duration's: its callers add what moves with T).
  void chain_at(const Curve& c, const BasisSample& b, int d, const Eigen::Vector2d& g, double* jac) const;
  // The name of per-sample row `row` (0 .. per_sample() - 1), as sample_rows() lays them out.
  std::string row_name(int row) const;
  // A car's equality from rest, h x z'''(0) = 0: one row at out (and jac, if not null).
  void straight_start(const Curve& c, double* out, double* jac) const;

  const PlanningProblem& problem_;
  const FlatnessPlannerParams& params_;
  const BSplineBasis& basis_;
  std::span<const BasisSample> cost_samples_;  // the cost's quadrature: the base samples
  std::vector<BasisSample> samples_;           // the constraints': base and added
  BasisSample at_start_;
  bool final_;
  bool at_rest_;  // starts (about) at rest: the heading is kept through z''
  bool goal_heading_ = false;
  bool straight_start_ = false;  // a car from rest: its first span is straight (see equality())
  bool deviation_on_points_ = false;  // the deviation rows are on the control points (extra rows)
  std::vector<Point> points_;
  int variables_ = 0;
  int duration_var_ = -1;
  double longest_ = 0.0;  // s: the longest the section can last
  int per_sample_ = 0;
  int extra_rows_ = 0;
  int sample_rows_ = 0;          // per-sample rows kept, all samples together
  std::vector<char> keep_;       // per sample, per_sample_ flags: the row is in the solver's program
  std::vector<int> first_row_;   // per sample, its first row in the solver's program
  Eigen::Vector2d target_ = Eigen::Vector2d::Zero();  // where the time cost aims
  Eigen::Vector2d heading_ = Eigen::Vector2d::UnitX();  // the start's heading, (cos, sin)
  std::vector<int> obstacles_;  // indices of the obstacles within reach
  std::vector<double> clearances_;  // the clearance asked from each of them
  std::array<bool, 4> walls_{};  // within reach: left, right, bottom, top
  std::array<double, 4> wall_clearances_{};
  std::vector<bool> avoid_, connect_;  // per neighbour: whether its rows are in
  std::vector<bool> soft_;             // per neighbour: its separation is a penalty in the cost
  std::vector<double> separations_;    // per neighbour: the separation asked at the start
  std::vector<std::pair<std::size_t, double>> departure_;  // from rest: sample, cos(w_max t) (extra rows)
  // The separation asked from a neighbour at sample s: from what the start has to the full one.
  double separation(std::size_t neighbour, double s) const;
  std::vector<FlatOutput> others_;     // per sample: neighbours', then the intuitive section's
};

}  // namespace robocoop::behaviours
