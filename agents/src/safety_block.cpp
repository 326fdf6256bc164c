#include "robocoop/agents/safety_block.hpp"

#include <algorithm>
#include <cmath>

#include "robocoop/behaviours/models/unicycle.hpp"

namespace robocoop::agents {

namespace {

// A report is brought forward with its own twist at most this long (as the planner does): past
// that, extrapolating says more about the model than about the neighbour.
constexpr double kMaxExtrapolation = 1.0;

}  // namespace

SafetyBlock::SafetyBlock(const RobotConfig& config, double control_dt)
    : config_(config), control_dt_(control_dt) {}

void SafetyBlock::lost(const behaviours::NeighbourState& last) {
  if (!enabled()) return;
  std::erase_if(silent_, [&](const Silent& s) { return s.last.id == last.id; });
  silent_.push_back({last});
}

SafetyBlock::Outcome SafetyBlock::filter(const Inputs& in) {
  Outcome out;
  if (!enabled()) {
    out.command = in.nominal;
    return out;
  }
  const behaviours::MotionLimits& lim = config_.limits;
  // Where a neighbour's report places it now, and how far off that may be: brought forward
  // with its twist, it is off by at most a_max t^2 / 2 while it keeps within a_max of it (the
  // same limits are assumed as this robot's); past the extrapolation, by v_max for every second
  // more. A neighbour gone silent may not hear this robot either: it is avoided alone.
  const auto add = [&](const behaviours::NeighbourState& n, bool reciprocal) {
    const double age = std::max(0.0, in.now - n.stamp);
    const double ahead = std::min(age, kMaxExtrapolation);
    const behaviours::Pose2 q = behaviours::integrate_unicycle(n.pose, n.twist, ahead);
    behaviours::SafetyNeighbour s;
    s.id = static_cast<int>(n.id);
    s.position = {q.x, q.y};
    s.heading = q.theta;
    s.velocity = n.twist.v * Eigen::Vector2d(std::cos(q.theta), std::sin(q.theta));
    s.turn_rate = n.twist.w;
    s.radius = n.radius;
    s.uncertainty = 0.5 * lim.a_max * ahead * ahead + lim.v_max * (age - ahead);
    s.speed_uncertainty = std::min(lim.a_max * age, 2.0 * lim.v_max);
    s.reciprocal = reciprocal;
    near_.push_back(s);
  };
  near_.clear();
  for (const behaviours::NeighbourState& n : in.neighbours) add(n, true);
  // The silent: dropped once heard again (they are in the table) or remembered long enough.
  std::erase_if(silent_, [&](const Silent& s) {
    const bool heard =
        std::any_of(in.neighbours.begin(), in.neighbours.end(),
                    [&](const behaviours::NeighbourState& n) { return n.id == s.last.id; });
    return heard || in.now - s.last.stamp > config_.neighbour_timeout + config_.safety.memory;
  });
  for (const Silent& s : silent_) add(s.last, false);

  behaviours::SafetyProblem p;
  p.pose = in.estimate;
  p.position_error = in.position_error;
  p.radius = config_.radius;
  p.limits = lim;
  if (config_.car_like) p.max_curvature = config_.car_like->max_curvature();
  p.nominal = in.nominal;
  p.previous = in.previous;
  p.control_dt = control_dt_;
  p.neighbours = near_;
  p.obstacles = in.obstacles;
  p.bounds = config_.bounds;
  const behaviours::SafetyResult r = behaviours::barrier_filter(p, config_.safety.barrier);
  if (r.changed) ++interventions_;
  out.command = r.command;
  out.stop_began = r.stopped && !stopping_;
  stopping_ = r.stopped;
  if (out.stop_began) {
    out.detail = r.binding.empty() ? "no safe command within reach" : "nearest: " + r.binding;
    if (r.binding == "neighbour") out.other = r.binding_id;
  }
  return out;
}

}  // namespace robocoop::agents
