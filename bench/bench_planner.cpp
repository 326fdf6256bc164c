// Solve time of one planned section, the standard case: 8 control points per axis,
// 14 samples, 5 obstacles within reach, 3 conflicting neighbours (their intuitive sections
// planned by the same planner), the robot moving. 256 variants of the case (start heading,
// obstacle and neighbour positions drawn from a fixed seed) are solved in turn, so that the
// median and p99 are over a spread of problems, not one problem repeated. Counters p50_ms and
// p99_ms are over every solve of the run; docs/PERFORMANCE.md has the figures.
#include <benchmark/benchmark.h>
#include <nlopt.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <vector>

#include "robocoop/behaviours/planning/flatness_planner.hpp"

namespace {

using namespace robocoop::behaviours;
using Eigen::Vector2d;

constexpr int kVariants = 256;

struct Case {
  PlanningProblem problem;
  std::vector<Obstacle> obstacles;
  std::vector<PlannedNeighbour> neighbours;
  Section intuitive;
};

Reference moving(const Vector2d& at, double heading, double v) {
  Reference r;
  r.pose = {at.x(), at.y(), heading};
  r.twist = {v, 0.0};
  return r;
}

PlanningProblem base(const Reference& from, const Vector2d& goal) {
  PlanningProblem p;
  p.start = 10.0;
  p.horizon = 2.0;
  p.update_period = 0.5;
  p.from = from;
  p.goal = goal;
  p.radius = 0.2;
  return p;
}

// Builds variant k; `with_neighbours` false gives the intuitive step (obstacles only).
void make_case(int k, const FlatnessPlanner& planner, bool with_neighbours, Case& c) {
  std::mt19937_64 rng(1000 + static_cast<unsigned>(k));
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double heading = 0.3 * u(rng);
  c.obstacles = {Circle{{1.6 + 0.2 * u(rng), 1.0 + 0.2 * u(rng)}, 0.4},
                 Circle{{1.9 + 0.2 * u(rng), -1.1 + 0.2 * u(rng)}, 0.3},
                 Circle{{-1.0 + 0.2 * u(rng), 1.2 + 0.2 * u(rng)}, 0.5},
                 Polygon{{{2.6, 0.5}, {3.2, 0.5}, {3.2, 1.3}, {2.6, 1.3}}},
                 Polygon{{{-0.1 + 0.1 * u(rng), -2.0}, {0.6, -2.0}, {0.4, -1.4}}}};
  c.problem = base(moving({0.0, 0.0}, heading, 0.4), {10.0, 0.0});
  c.problem.obstacles = c.obstacles;
  c.neighbours.clear();
  if (!with_neighbours) return;
  // The robot's own intuitive section, then three neighbours': one head on, two crossing.
  const PlanOutcome own = planner.plan(c.problem);
  c.intuitive = own.section;
  // Near enough that their sections come within reach of this one's: real conflicts.
  const Reference starts[3] = {moving({2.2 + 0.2 * u(rng), 0.15 * u(rng)}, M_PI, 0.4),
                               moving({0.9 + 0.2 * u(rng), -1.2}, M_PI / 2, 0.4),
                               moving({1.2 + 0.2 * u(rng), 1.6}, -M_PI / 2, 0.3)};
  const Vector2d goals[3] = {{-8.0, 0.0}, {1.5, 8.0}, {1.8, -8.0}};
  for (int j = 0; j < 3; ++j) {
    PlanningProblem pj = base(starts[j], goals[j]);
    pj.obstacles = c.obstacles;
    const PlanOutcome o = planner.plan(pj);
    c.neighbours.push_back({o.section, 0.2, true, false});
  }
}

// Whether the planned section had to differ from the intuitive one (the conflicts are real).
bool deviates(const Section& planned, const Section& intuitive) {
  double far = 0.0;
  for (int k = 0; k <= 20; ++k) {
    const double t = planned.start + planned.duration * k / 20.0;
    far = std::max(far, (flat_at(planned, t).z - flat_at(intuitive, t).z).norm());
  }
  return far > 0.05;
}

// The arguments: the smoothness weight in thousandths (5: the default, 5e-3), and rate_every
// (3: the default; 1: every rate row at every sample, as before 0.9.0).
void solve_cases(benchmark::State& state, bool with_neighbours) {
  FlatnessPlannerParams params;  // 8 control points, degree 3, 14 samples
  params.smoothness = 1e-3 * static_cast<double>(state.range(0));
  params.rate_every = static_cast<int>(state.range(1));
  const FlatnessPlanner planner(params);
  std::vector<Case> cases(kVariants);
  for (int k = 0; k < kVariants; ++k) {
    make_case(k, planner, with_neighbours, cases[static_cast<std::size_t>(k)]);
    Case& c = cases[static_cast<std::size_t>(k)];
    c.problem.obstacles = c.obstacles;  // the spans point into this case's own vectors
    c.problem.neighbours = c.neighbours;
    c.problem.intuitive = with_neighbours ? &c.intuitive : nullptr;
  }
  std::vector<double> ms;
  std::vector<int> evals;
  int solved = 0, deviated = 0, k = 0;
  for (auto _ : state) {
    const Case& c = cases[static_cast<std::size_t>(k++ % kVariants)];
    const auto t0 = std::chrono::steady_clock::now();
    const PlanOutcome o = planner.plan(c.problem, with_neighbours ? &c.intuitive : nullptr);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    solved += o.solved ? 1 : 0;
    evals.push_back(o.evaluations);
    deviated += with_neighbours && o.solved && deviates(o.section, c.intuitive) ? 1 : 0;
    benchmark::DoNotOptimize(o.section.points.data());
  }
  std::sort(ms.begin(), ms.end());
  std::sort(evals.begin(), evals.end());
  state.counters["evals_p50"] = evals[evals.size() / 2];
  state.counters["evals_p99"] = evals[evals.size() * 99 / 100];
  state.counters["evals_p90"] = evals[evals.size() * 90 / 100];
  state.counters["evals_p95"] = evals[evals.size() * 95 / 100];
  state.counters["evals_p97"] = evals[evals.size() * 97 / 100];
  const auto at = [&](double q) { return ms[std::min(ms.size() - 1, static_cast<std::size_t>(q * ms.size()))]; };
  state.counters["p50_ms"] = at(0.50);
  state.counters["p99_ms"] = at(0.99);
  state.counters["solved_share"] = static_cast<double>(solved) / static_cast<double>(ms.size());
  if (with_neighbours) state.counters["deviated_share"] = static_cast<double>(deviated) / static_cast<double>(ms.size());
}

// The planned step of the standard case: 5 obstacles, 3 neighbours, the deviation constraint.
void BM_PlannedSection(benchmark::State& state) { solve_cases(state, true); }
// The intuitive step of the same cases: obstacles only.
void BM_IntuitiveSection(benchmark::State& state) { solve_cases(state, false); }

// What one evaluation of NLopt's SLSQP costs as the rows grow, at the standard case's 12
// variables: a smooth convex cost and `rows` linear inequalities (some of them active at the
// solution), solved from the same start. The counter us_per_eval is the whole solve's time
// over its evaluations: the reason rows that cannot bind are screened out (docs/planning.md).
void BM_SlsqpRows(benchmark::State& state) {
  const unsigned n = 12;
  const int rows = static_cast<int>(state.range(0));
  struct Data {
    int evaluations = 0;
  } data;
  const auto cost = [](unsigned k, const double* x, double* grad, void* d) {
    ++static_cast<Data*>(d)->evaluations;
    double f = 0.0;
    for (unsigned i = 0; i < k; ++i) {
      const double e = x[i] - 1.0 - 0.1 * i;
      f += e * e + 0.1 * std::pow(x[i], 4);
      if (grad) grad[i] = 2.0 * e + 0.4 * std::pow(x[i], 3);
    }
    return f;
  };
  const auto linear = [](unsigned m, double* out, unsigned k, const double* x, double* jac, void*) {
    for (unsigned j = 0; j < m; ++j) {
      double g = -3.0 - 0.01 * j;
      for (unsigned i = 0; i < k; ++i) {
        const double a = std::sin(1.0 + 0.37 * j + 0.11 * i);
        g += a * x[i];
        if (jac) jac[j * k + i] = a;
      }
      out[j] = g;
    }
  };
  double seconds = 0.0;
  for (auto _ : state) {
    nlopt::opt opt(nlopt::LD_SLSQP, n);
    opt.set_min_objective(cost, &data);
    opt.add_inequality_mconstraint(linear, nullptr, std::vector<double>(static_cast<std::size_t>(rows), 1e-4));
    opt.set_maxeval(150);
    opt.set_xtol_rel(1e-6);
    std::vector<double> x(n, 0.0);
    double f = 0.0;
    const auto t0 = std::chrono::steady_clock::now();
    try {
      opt.optimize(x, f);
    } catch (const std::exception&) {
    }
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(x.data());
  }
  state.counters["us_per_eval"] = 1e6 * seconds / std::max(1, data.evaluations);
  state.counters["evals"] = static_cast<double>(data.evaluations) / static_cast<double>(state.iterations());
}

BENCHMARK(BM_SlsqpRows)->ArgName("rows")->Arg(25)->Arg(50)->Arg(100)->Arg(200)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_PlannedSection)
    ->ArgNames({"smoothness_e3", "rate_every"})
    ->Args({5, 3})
    ->Args({1, 3})
    ->Args({5, 1})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2048);
BENCHMARK(BM_IntuitiveSection)
    ->ArgNames({"smoothness_e3", "rate_every"})
    ->Args({5, 3})
    ->Args({1, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2048);

}  // namespace

BENCHMARK_MAIN();
