// Cost of the Safety block per robot per control period (target: at most 5 µs): the barrier
// filter alone on a robot at speed among neighbours, obstacles and the walls; the half-plane
// programme it solves, by its number of rows; and the Safety block as the robot calls it, with
// the neighbour list it builds from the table. The robot's pose is cycled over 64 variants so
// that neither the branches nor the result are one case repeated. docs/PERFORMANCE.md has the
// figures.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <random>
#include <span>
#include <utility>
#include <vector>

#include "robocoop/agents/robot_config.hpp"
#include "robocoop/agents/safety_block.hpp"
#include "robocoop/behaviours/communication/neighbour_table.hpp"
#include "robocoop/behaviours/safety/barrier_filter.hpp"
#include "robocoop/behaviours/safety/halfplane_qp.hpp"

namespace {

using namespace robocoop::behaviours;
using robocoop::agents::RobotConfig;
using robocoop::agents::SafetyBlock;

constexpr int kPoses = 64;
constexpr double kControlDt = 0.02;
constexpr double kPi = std::numbers::pi;

const MotionLimits kLimits{0.5, 1.5, 0.5, 3.0};
const Twist kCruise{0.4, 0.3};
const Pose2 kCentre{4.0, 4.0, 0.3};
// A 10 m arena: from the centre two walls are within the filter's reach, two are not.
const std::pair<Eigen::Vector2d, Eigen::Vector2d> kBounds{{0.0, 0.0}, {10.0, 10.0}};

Eigen::Vector2d at(const Pose2& p) {
  return {p.x, p.y};
}

// Small moves of the robot around the centre: the rows' numbers change, their set hardly.
std::vector<Pose2> poses() {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> off(-0.05, 0.05), turn(-0.1, 0.1);
  std::vector<Pose2> out(kPoses);
  for (Pose2& p : out) p = {kCentre.x + off(rng), kCentre.y + off(rng), kCentre.theta + turn(rng)};
  return out;
}

// Neighbours 0.8-3 m around the centre, every other one heading toward the robot, the rest
// crossing or drawing away. The first comes head on at the distance where the filter starts to
// brake: with the poses' jitter, some cases pass the command, some change it, some stop, so
// that every path of the filter is measured, not only the cheap one where nothing binds.
std::vector<SafetyNeighbour> neighbours(int count) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> range(0.8, 3.0), angle(-kPi, kPi), speed(0.1, 0.5),
      spread(-0.4, 0.4), error(0.0, 0.05);
  std::vector<SafetyNeighbour> out(count);
  for (int k = 0; k < count; ++k) {
    SafetyNeighbour& n = out[k];
    const bool head_on = k == 0;
    const double bearing = head_on ? kCentre.theta : angle(rng);
    n.position = at(kCentre) + (head_on ? 0.94 : range(rng)) *
                                   Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    n.heading = head_on ? bearing + kPi : k % 2 == 0 ? bearing + kPi + spread(rng) : angle(rng);
    n.velocity =
        (head_on ? 0.3 : speed(rng)) * Eigen::Vector2d(std::cos(n.heading), std::sin(n.heading));
    n.id = k;
    n.turn_rate = head_on ? 0.0 : spread(rng);
    n.uncertainty = head_on ? 0.0 : error(rng);
    n.speed_uncertainty = head_on ? 0.0 : 2.0 * error(rng);
    n.radius = 0.2;
    n.reciprocal = true;
  }
  return out;
}

// Circles and convex 4-6 gons whose nearest point is 0.5-3 m from the centre.
std::vector<Obstacle> obstacles(int count) {
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> clearance(0.5, 3.0), angle(-kPi, kPi), size(0.15, 0.5);
  std::uniform_int_distribution<int> sides(4, 6);
  std::vector<Obstacle> out;
  for (int k = 0; k < count; ++k) {
    const double bearing = angle(rng), r = size(rng);
    const Eigen::Vector2d centre =
        at(kCentre) + (clearance(rng) + r) * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
    if (k % 2 == 0) {
      out.emplace_back(Circle{centre, r});
      continue;
    }
    Polygon poly;
    const int n = sides(rng);
    const double phase = angle(rng);
    for (int j = 0; j < n; ++j) {
      const double a = phase + 2.0 * kPi * j / n;
      poly.vertices.push_back(centre + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
    }
    out.emplace_back(std::move(poly));
  }
  return out;
}

SafetyProblem problem(std::span<const SafetyNeighbour> ns, std::span<const Obstacle> os) {
  SafetyProblem p;
  p.radius = 0.2;
  p.limits = kLimits;
  p.nominal = kCruise;
  p.previous = kCruise;
  p.control_dt = kControlDt;
  p.neighbours = ns;
  p.obstacles = os;
  p.bounds = kBounds;
  return p;
}

void BM_BarrierFilter(benchmark::State& state) {
  const std::vector<SafetyNeighbour> ns = neighbours(static_cast<int>(state.range(0)));
  const std::vector<Obstacle> os = obstacles(static_cast<int>(state.range(1)));
  const std::vector<Pose2> ps = poses();
  SafetyProblem p = problem(ns, os);
  const BarrierParams params;
  // What the cases ask of the filter, outside the timing: rows kept, commands changed, stops.
  double rows = 0.0, changed = 0.0, stopped = 0.0;
  for (const Pose2& pose : ps) {
    p.pose = pose;
    const SafetyResult r = barrier_filter(p, params);
    rows += r.rows;
    changed += r.changed ? 1.0 : 0.0;
    stopped += r.stopped ? 1.0 : 0.0;
  }
  int k = 0;
  for (auto _ : state) {
    p.pose = ps[k];
    SafetyResult r = barrier_filter(p, params);
    benchmark::DoNotOptimize(r);
    k = (k + 1) % kPoses;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["rows"] = rows / kPoses;
  state.counters["changed_share"] = changed / kPoses;
  state.counters["stopped_share"] = stopped / kPoses;
}
BENCHMARK(BM_BarrierFilter)
    ->ArgNames({"neighbours", "obstacles"})
    ->Args({0, 0})
    ->Args({4, 2})
    ->Args({8, 4})
    ->Args({16, 8})
    ->Args({32, 8});

// Feasible by construction: every row holds at a random point with some slack to spare, and the
// target lies off that point, so that most programmes end on a boundary.
struct Programme {
  Eigen::Vector2d target;
  std::vector<HalfPlane> rows;
};

std::vector<Programme> programmes(int rows) {
  std::mt19937_64 rng(43);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), angle(-kPi, kPi), slack(0.0, 0.3);
  std::vector<Programme> out(kPoses);
  for (Programme& q : out) {
    const Eigen::Vector2d inside(unit(rng), unit(rng));
    q.target = inside + Eigen::Vector2d(unit(rng), unit(rng));
    for (int k = 0; k < rows; ++k) {
      const double a = angle(rng);
      const Eigen::Vector2d n(std::cos(a), std::sin(a));
      q.rows.push_back({n, n.dot(inside) - slack(rng)});
    }
  }
  return out;
}

void BM_HalfPlaneQp(benchmark::State& state) {
  const std::vector<Programme> qs = programmes(static_cast<int>(state.range(0)));
  double moved = 0.0;
  for (const Programme& q : qs) {
    const std::optional<Eigen::Vector2d> u = closest_in_halfplanes(q.target, q.rows);
    if (!u) {
      state.SkipWithError("a feasible programme found infeasible");
      return;
    }
    moved += *u != q.target ? 1.0 : 0.0;
  }
  int k = 0;
  for (auto _ : state) {
    std::optional<Eigen::Vector2d> u = closest_in_halfplanes(qs[k].target, qs[k].rows);
    benchmark::DoNotOptimize(u);
    k = (k + 1) % kPoses;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["moved_share"] = moved / kPoses;
}
BENCHMARK(BM_HalfPlaneQp)->ArgName("rows")->Arg(4)->Arg(16)->Arg(48);

// The block as Robot::make_safe calls it: the neighbour table's states (reports up to 0.1 s
// old, brought forward to now by the block), the robot's obstacles, the walls from its config.
void BM_SafetyBlock(benchmark::State& state) {
  constexpr double kNow = 10.0;
  const std::vector<SafetyNeighbour> heard = neighbours(8);
  std::vector<NeighbourState> table;
  std::mt19937_64 rng(53);
  std::uniform_real_distribution<double> age(0.0, 0.1);
  for (const SafetyNeighbour& n : heard) {
    NeighbourState s;
    s.id = static_cast<std::uint32_t>(n.id);
    s.stamp = kNow - age(rng);
    s.pose = {n.position.x(), n.position.y(), n.heading};
    s.twist = {n.velocity.norm(), n.turn_rate};
    s.radius = n.radius;
    table.push_back(s);
  }
  const std::vector<Obstacle> os = obstacles(4);
  const std::vector<Pose2> ps = poses();
  RobotConfig config;
  config.limits = kLimits;
  config.bounds = kBounds;
  SafetyBlock block(config, kControlDt);
  SafetyBlock::Inputs in;
  in.now = kNow;
  in.nominal = kCruise;
  in.previous = kCruise;
  in.neighbours = table;
  in.obstacles = os;
  int k = 0;
  for (auto _ : state) {
    in.estimate = ps[k];
    SafetyBlock::Outcome out = block.filter(in);
    benchmark::DoNotOptimize(out);
    k = (k + 1) % kPoses;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["changed_share"] =
      static_cast<double>(block.interventions()) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_SafetyBlock);

}  // namespace

BENCHMARK_MAIN();
