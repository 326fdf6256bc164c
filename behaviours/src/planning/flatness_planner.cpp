#include "robocoop/behaviours/planning/flatness_planner.hpp"

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

#include "robocoop/behaviours/planning/section_program.hpp"

namespace robocoop::behaviours {

namespace {

struct Counted {
  const SectionProgram* program;
  int evaluations = 0;
  // Instead of the cost, the distance from this guess: SLSQP looks for the nearest point that
  // keeps every row.
  const std::vector<double>* anchor = nullptr;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  auto* c = static_cast<Counted*>(data);
  ++c->evaluations;
  if (c->anchor) {
    double f = 0.0;
    for (unsigned i = 0; i < n; ++i) {
      const double d = x[i] - (*c->anchor)[i];
      f += d * d;
      if (grad) grad[i] = 2.0 * d;
    }
    return f;
  }
  return c->program->cost(x, grad);
}

void inequalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  (void)m;
  (void)n;
  static_cast<Counted*>(data)->program->inequality(x, result, grad);
}

void equalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  (void)m;
  (void)n;
  static_cast<Counted*>(data)->program->equality(x, result, grad);
}

// The worst violation of the solver's own program at x: its rows at its samples, and |h|.
double program_violation(const SectionProgram& program, const double* x) {
  std::vector<double> g(static_cast<std::size_t>(program.inequalities()));
  std::vector<double> h(static_cast<std::size_t>(program.equalities()));
  program.inequality(x, g.data(), nullptr);
  program.equality(x, h.data(), nullptr);
  double worst = 0.0;
  for (double v : g) worst = std::max(worst, v);
  for (double v : h) worst = std::max(worst, std::abs(v));
  return worst;
}

}  // namespace

FlatnessPlanner::FlatnessPlanner(const FlatnessPlannerParams& params)
    : params_(params),
      basis_(params.control_points, params.degree),
      sampled_(sample_basis(basis_, params.samples)),
      dense_(sample_basis(basis_, 10 * params.samples)),
      at_start_(sample_at(basis_, 0.0)) {}

bool FlatnessPlanner::final_approach(const PlanningProblem& problem) const {
  if (!problem.goal) return false;
  const Eigen::Vector2d at(problem.from.pose.x, problem.from.pose.y);
  return (*problem.goal - at).norm() < params_.final_distance + problem.update_period * problem.limits.v_max;
}

PlanOutcome FlatnessPlanner::plan(const PlanningProblem& problem, const Section* warm) const {
  const bool final = final_approach(problem);
  SectionProgram program(problem, params_, basis_, sampled_, at_start_, final);
  // SLSQP is local: from the warm start, then straight at the aim, then detours to the right
  // and to the left (right first, so that robots meeting head-on pass each other the same way),
  // until one converges to a feasible section. Only a spline is a warm start: a section at rest
  // is degenerate (no speed, no heading), and a braking one stops early, its guess standing
  // still for most of the horizon (where the rate rows are at their worst: the intuitive steps
  // after a fallback failed from it in clutter).
  static constexpr double kTurns[] = {0.0, -0.6, 0.6, -1.2, 1.2};
  const bool has_warm = warm && warm->kind == Section::Kind::spline;
  PlanOutcome best;
  bool have = false;
  int evaluations = 0;
  for (int attempt = has_warm ? -1 : 0; attempt < static_cast<int>(std::size(kTurns)); ++attempt) {
    const int left = params_.evaluation_budget - evaluations;
    if (have && left < params_.max_evaluations / 4) break;  // too little left to converge from a new start
    std::vector<double> x = attempt < 0 ? program.initial(warm) : program.initial(nullptr, kTurns[attempt]);
    PlanOutcome out = solve(program, x, std::max(left, 1));
    evaluations += out.evaluations;
    out.final_approach = final;
    // The first outcome stands unless a later one is better: solved where it was not, solved by
    // a solver that converged where it had given up, or cheaper.
    const bool better = !have || (out.solved && !best.solved) ||
                        (out.solved && best.solved && ((out.converged && !best.converged) ||
                                                       (out.converged == best.converged && out.cost < best.cost)));
    if (better) best = out;
    have = true;
    if (best.solved && best.converged) break;
  }
  if (!best.solved && !problem.max_curvature &&
      params_.evaluation_budget - evaluations >= params_.max_evaluations / 4) {
    // Last, along the start's own arc, slowing: near a braking arc, which keeps every rate
    // limit, where the straight guesses led SLSQP to points it could not leave. (A car's
    // guesses are drivable arcs already.)
    std::vector<double> x = program.initial_along_the_arc();
    // First the nearest point to it that keeps every row, then, from there, the cost (the
    // feasible point stands if that fails).
    PlanOutcome out = solve(program, x, params_.evaluation_budget - evaluations, true);
    evaluations += out.evaluations;
    if (out.solved) {
      std::vector<double> y = x;
      PlanOutcome better = solve(program, y, std::max(1, params_.evaluation_budget - evaluations));
      evaluations += better.evaluations;
      if (better.solved) out = better;
    }
    out.final_approach = final;
    if (out.solved) best = out;
  }
  best.evaluations = evaluations;
  return best;
}

PlanOutcome FlatnessPlanner::solve(SectionProgram& program, std::vector<double>& x, int budget,
                                   bool feasibility) const {
  PlanOutcome out;
  const double accept = 10.0 * params_.tolerance;
  constexpr double kProgress = 0.9;  // a round that leaves its rows broken by more than this share of the last's has stalled
  double previous_own = std::numeric_limits<double>::infinity();
  // Between the samples a solution may break a limit: where it does (at ten times the samples)
  // the constraints are added there and the solve resumed, twice at most.
  for (int round = 0;; ++round) {
    const std::vector<double> anchor = x;
    Counted counted{&program, 0, feasibility ? &anchor : nullptr};
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(program.variables()));
    opt.set_min_objective(objective, &counted);
    opt.add_inequality_mconstraint(
        inequalities, &counted, std::vector<double>(static_cast<std::size_t>(program.inequalities()), 0.1 * params_.tolerance));
    opt.add_equality_mconstraint(equalities, &counted,
                                 std::vector<double>(static_cast<std::size_t>(program.equalities()), 0.1 * params_.tolerance));
    // The bounds hold the feasible set (SectionProgram::bounds): a start outside is moved in.
    const std::vector<double> lo = program.lower_bounds(), hi = program.upper_bounds();
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = std::clamp(x[i], lo[i], hi[i]);
    opt.set_lower_bounds(lo);
    opt.set_upper_bounds(hi);
    opt.set_maxeval(std::min(params_.max_evaluations, budget - out.evaluations));
    opt.set_xtol_rel(1e-6);
    opt.set_ftol_abs(1e-9);
    if (params_.max_solve_time > 0.0) opt.set_maxtime(params_.max_solve_time);
    double f = 0.0;
    nlopt::result result = nlopt::FAILURE;
    bool gave_up = false;
    try {
      result = opt.optimize(x, f);
    } catch (const std::exception&) {
      // NLopt leaves its best point in x (SLSQP gives up on an incompatible linearisation, or
      // on round-off): it is judged below like any other, but another start may do better.
      gave_up = true;
    }
    out.converged = !gave_up && result != nlopt::MAXEVAL_REACHED && result != nlopt::MAXTIME_REACHED;
    out.evaluations += counted.evaluations;
    bool finite = true;
    for (double v : x) finite = finite && std::isfinite(v);
    if (!finite) {
      out.failure = "the solver's result is not finite";
      return out;
    }
    out.max_violation = program.worst_violation(x.data(), dense_);
    out.section = program.section(x.data());
    if (out.max_violation <= accept) {
      out.solved = true;
      out.cost = program.cost(x.data(), nullptr);
      return out;
    }
    // A solve resumes (with more samples where a limit breaks between them) while it makes
    // progress: SLSQP, restarted, may go on from where it stalled; but once a round has left
    // its own rows as broken as the round before did, another would too.
    const double own = program_violation(program, x.data());
    const bool stalled = own > accept && own > kProgress * previous_own;
    previous_own = own;
    const std::vector<double> v = stalled ? std::vector<double>{} : program.violation_at(x.data(), dense_);
    std::vector<BasisSample> more;
    for (std::size_t k = 0; k < v.size() && more.size() < 8; ++k) {
      const bool peak = v[k] > 0.5 * accept && (k == 0 || v[k] >= v[k - 1]) && (k + 1 == v.size() || v[k] >= v[k + 1]);
      if (peak) more.push_back(dense_[k]);
    }
    if (round == 2 || more.empty() || result == nlopt::MAXTIME_REACHED || out.evaluations >= budget) {
      out.failure = "infeasible: " + program.worst_constraint(x.data(), dense_) + " violated by " +
                    std::to_string(out.max_violation) +
                    (result == nlopt::MAXEVAL_REACHED   ? " (evaluation cap reached)"
                     : result == nlopt::MAXTIME_REACHED ? " (time cap reached)"
                                                        : "");
      return out;
    }
    program.add_samples(more);
  }
}

bool collision_conflict(const Eigen::Vector2d& zi, const Eigen::Vector2d& zj, double d_sec, double v_max,
                        double horizon) {
  return (zi - zj).norm() <= d_sec + 2.0 * v_max * horizon;
}

bool communication_conflict(const Eigen::Vector2d& zi, const Eigen::Vector2d& zj, double comm_range, double v_max,
                            double horizon) {
  return (zi - zj).norm() + 2.0 * v_max * horizon >= comm_range;
}

}  // namespace robocoop::behaviours
