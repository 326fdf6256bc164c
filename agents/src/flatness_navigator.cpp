#include "robocoop/agents/flatness_navigator.hpp"

#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "robocoop/behaviours/planning/guide.hpp"

namespace robocoop::agents {

using behaviours::Reference;
using behaviours::Section;

namespace {

constexpr double kEps = 1e-9;
// Beyond this distance from its reference the robot is re-planned from where it is, at rest.
constexpr double kReanchor = 0.5;  // m
// Beyond this, at a section boundary, the next section starts offset onto the robot.
constexpr double kDrift = 0.05;    // m
constexpr double kRest = 1e-3;      // m/s: below this the robot counts as at rest
// After a failed solve from rest, a turn toward the way on is tried when it is this far off.
constexpr double kTurnFallback = 0.2;  // rad
// Facing an obstacle: the heading within about 70 degrees of the way into it.
constexpr double kFacing = 0.35;
// At rest too close to a neighbour in the way, it turns across unless already heading within
// about 0.3 rad of that.
constexpr double kAcross = 0.95;

// The unit direction from `at` to `way`, none when they coincide.
std::optional<Eigen::Vector2d> unit_toward(const Eigen::Vector2d& at, const Eigen::Vector2d& way) {
  const Eigen::Vector2d to = way - at;
  if (to.norm() < kEps) return std::nullopt;
  return to.normalized();
}

// Across `away` (the unit direction away from what is too close) on the side of `to` (the unit
// way on); with the way straight into it, to its right.
Eigen::Vector2d across_on_the_way_side(const Eigen::Vector2d& away, const Eigen::Vector2d& to) {
  const Eigen::Vector2d along(-away.y(), away.x());
  return along.dot(to) >= 0.0 ? along : Eigen::Vector2d(-along);
}

// p turned by angle a about c.
Eigen::Vector2d rotated_about(const Eigen::Vector2d& p, const Eigen::Vector2d& c, double a) {
  const Eigen::Vector2d d = p - c;
  return c + Eigen::Vector2d(std::cos(a) * d.x() - std::sin(a) * d.y(), std::sin(a) * d.x() + std::cos(a) * d.y());
}

}  // namespace

FlatnessNavigator::FlatnessNavigator(const RobotConfig& config, const RobotTiming& timing,
                                     std::vector<PlannerFault> faults, std::uint64_t fault_seed)
    : config_(config),
      timing_(timing),
      planner_(config.flatness),
      faults_(std::move(faults)),
      fault_rng_(fault_seed) {}

bool FlatnessNavigator::injected_failure(double start) {
  for (const PlannerFault& f : faults_)
    if (start >= f.from && start < f.to && fault_rng_.bernoulli(f.share)) return true;
  return false;
}

behaviours::PlanningProblem FlatnessNavigator::problem(const Inputs& in, double start, const Reference& from) const {
  behaviours::PlanningProblem p;
  p.start = start;
  p.horizon = timing_.horizon;
  p.update_period = timing_.strategy_period;
  p.from = from;
  p.goal = in.objective;
  p.goal_heading = in.goal_heading;
  p.radius = config_.planning_radius();
  p.limits = in.limits;
  p.comm_range = config_.comm_range;
  p.obstacles = in.obstacles;
  p.bounds = config_.bounds;
  p.cost = in.cost;
  p.aim = aim_;
  if (config_.car_like) p.max_curvature = config_.car_like->max_curvature();
  return p;
}

behaviours::PlanOutcome FlatnessNavigator::solve(const behaviours::PlanningProblem& p, const Section* warm,
                                                 PlannerStats& stats) {
  const auto t0 = std::chrono::steady_clock::now();
  behaviours::PlanOutcome out;
  if (injected_failure(p.start)) {
    // As a solver that gave up would: no section, the robot falls back.
    out.failure = "injected fault (disturbances: planner_failure)";
  } else {
    out = planner_.plan(p, warm);
  }
  stats.solve_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  ++stats.solves;
  return out;
}

std::optional<Eigen::Vector2d> FlatnessNavigator::aim(const Inputs& in, const Reference& from) const {
  if (!in.objective || !config_.flatness.aim_around_obstacles) return std::nullopt;
  const std::vector<Eigen::Vector2d> path =
      behaviours::guide_path(config_.guide({from.pose.x, from.pose.y}, *in.objective, in.obstacles));
  return behaviours::point_along(path, config_.flatness.lookahead * timing_.horizon * in.limits.v_max);
}

Reference FlatnessNavigator::step(const Inputs& in, std::vector<Notice>& notices, PlannerStats& stats) {
  const double Tc = timing_.strategy_period;
  const double brake = in.limits.a_max, turn_brake = in.limits.dw_max;
  bool prepare = false;
  if (!started_) {
    // Until the first section is planned, the robot stays where it is.
    current_ = behaviours::braking_section({in.estimate, {}}, in.now, brake, Tc, turn_brake);
    next_start_ = in.now + Tc;
    started_ = true;
    prepare = true;
  } else if (in.now >= next_start_ - kEps) {
    current_ = next_;
    next_start_ += Tc;
    prepare = true;
  }

  if (prepare) {
    braking_ = false;
    // Intuitive step: obstacles only, from the state the executed section reaches at tau_{k+1}.
    const Reference now_ref = behaviours::reference_at(current_, in.now, in.estimate.theta);
    const Eigen::Vector2d drift(in.estimate.x - now_ref.pose.x, in.estimate.y - now_ref.pose.y);
    // Held back (by the safety layer, a push): behind a reference under way, having gone less
    // than a quarter of what the reference goes in a period, two periods running. The section
    // offset onto the robot (below) keeps the reference's speed by continuity, so it ran ahead by
    // v T_c again each period: at 0.92 m/s, 0.46 m, under kReanchor, and a robot the safety layer
    // held next to an obstacle stood so for 90 s (cross-2 of the suite). (The robot's own way
    // in the period, not how far behind it is: a noisy estimate is behind at times, and moves.)
    const Eigen::Vector2d at_now(in.estimate.x, in.estimate.y);
    const Eigen::Vector2d along(std::cos(now_ref.pose.theta), std::sin(now_ref.pose.theta));
    const bool held = now_ref.twist.v > kRest && -drift.dot(along) > kDrift && last_estimate_ &&
                      (at_now - *last_estimate_).norm() < 0.25 * now_ref.twist.v * Tc;
    last_estimate_ = at_now;
    held_ = held ? held_ + 1 : 0;
    const bool reanchor = drift.norm() > kReanchor || held_ >= 2;
    if (reanchor) {
      held_ = 0;
      current_ = behaviours::braking_section({in.estimate, {}}, in.now, brake, next_start_ - in.now, turn_brake);
    }
    from_ = behaviours::reference_at(current_, next_start_, in.estimate.theta);
    if (!reanchor && drift.norm() > kDrift) {
      // The robot is off its reference by more than tracking explains (a disturbance it could
      // not beat at its limits): the next section starts where the robot is, offset as it is
      // now, not where the reference will be, so the robot is not left chasing it. (Re-anchored,
      // the section already starts on the robot.)
      from_.pose.x += drift.x();
      from_.pose.y += drift.y();
    }
    const Eigen::Vector2d at(from_.pose.x, from_.pose.y);
    const bool arrived =
        in.objective && from_.twist.v < kRest && (*in.objective - at).norm() < 0.5 * config_.goal_tolerance;
    aim_ = arrived ? std::nullopt : aim(in, from_);
    const Eigen::Vector2d way = aim_ ? *aim_ : in.objective ? *in.objective : at;
    const double off = (way - at).norm() > kEps
                           ? std::abs(behaviours::wrap_angle(std::atan2(way.y() - at.y(), way.x() - at.x()) - from_.pose.theta))
                           : 0.0;
    // A unicycle at rest may turn on the spot first.
    const bool turns_at_rest = turns_in_place() && from_.twist.v < kRest;
    // At rest closer than the separation to a neighbour in the way: across first (see across()).
    const std::optional<Eigen::Vector2d> crossing =
        turns_at_rest && in.objective ? across(in, at, way) : std::nullopt;
    const Eigen::Vector2d h(std::cos(from_.pose.theta), std::sin(from_.pose.theta));
    if (!in.objective || arrived) {
      intuitive_ = behaviours::braking_section(from_, next_start_, brake, Tc, turn_brake);  // stay
    } else if (final_toward(*in.objective)) {
      // The final approach of free duration (seed §2) is planned once: planned again from a
      // state a little off it, near the goal, it could end in a cusp; it goes on instead.
      intuitive_ = current_;
    } else if (crossing && h.dot(*crossing) < kAcross) {
      intuitive_ = turn_toward(at + *crossing);
    } else if (!crossing && turns_at_rest && off > config_.flatness.turn_in_place) {
      // At rest with the way on behind: the flat output cannot turn on the spot, so turn first.
      intuitive_ = turn_toward(way);
    } else if (const auto away = turns_at_rest ? way_out(in, at, way) : std::nullopt; away) {
      // At rest within the clearance of an obstacle, facing it: a section sets off forward, so
      // it would graze the obstacle; turn away from it first.
      intuitive_ = turn_toward(at + *away);
    } else if (turns_at_rest && recover_) {
      // The planned step found nothing from here last period (a neighbour in the way): face a
      // way out first.
      recover_ = false;
      const double heading = free_heading(in, at, way, stuck_);
      intuitive_ = turn_toward(at + Eigen::Vector2d(std::cos(heading), std::sin(heading)));
    } else {
      const behaviours::PlanningProblem p = problem(in, next_start_, from_);
      const behaviours::PlanOutcome o = solve(p, &current_, stats);
      if (o.solved) {
        intuitive_ = o.section;
      } else {
        ++stats.failures;
        notices.push_back({"planner_fallback", "intuitive section: " + o.failure});
        // From rest a turn may open the way: toward the way on the first time when it is off the
        // heading, else to a way out (another each time); a car (and a robot under way) brakes.
        if (turns_at_rest) {
          ++stuck_;
          const double heading = stuck_ == 1 && off > kTurnFallback
                                     ? std::atan2(way.y() - at.y(), way.x() - at.x())
                                     : free_heading(in, at, way, stuck_);
          intuitive_ = turn_toward(at + Eigen::Vector2d(std::cos(heading), std::sin(heading)));
        } else {
          intuitive_ = behaviours::braking_section(from_, next_start_, brake, Tc, turn_brake);
        }
      }
    }
    next_ = intuitive_;
    planned_ = false;
    // Half a period later (on a control step) the neighbours' intuitive sections are in.
    plan_at_ = next_start_ - Tc + std::round(0.5 * Tc / timing_.control_dt) * timing_.control_dt;
  }

  if (!planned_ && in.now >= plan_at_ - kEps) {
    planned_ = true;
    // Planned step: conflicts with the neighbours' intuitive sections at tau_{k+1}.
    conflicts_.clear();
    const Eigen::Vector2d zi(from_.pose.x, from_.pose.y);
    for (const NeighbourSection& n : in.neighbours) {
      const Eigen::Vector2d zj = behaviours::flat_at(n.section, next_start_).z;
      const bool avoid = behaviours::collision_conflict(zi, zj, config_.planning_radius() + n.radius, in.limits.v_max, timing_.horizon);
      const bool connect = config_.keep_connected && (zi - zj).norm() <= config_.comm_range &&
                           behaviours::communication_conflict(zi, zj, config_.comm_range, in.limits.v_max, timing_.horizon);
      if (avoid || connect) conflicts_.push_back({n.section, n.radius, avoid, connect});
    }
    if (!conflicts_.empty() && in.objective && intuitive_.kind == Section::Kind::spline) {
      behaviours::PlanningProblem p = problem(in, next_start_, from_);
      p.neighbours = conflicts_;
      p.intuitive = &intuitive_;
      if (p.aim && config_.flatness.keep_right != 0.0) {
        // Keep to the right (robocoop's addition, docs/planning.md): in a conflict the aim turns
        // clockwise about the start, so that robots meeting head on pass each other on the same
        // side instead of negotiating it through their constraints alone.
        p.aim = rotated_about(*p.aim, zi, -config_.flatness.keep_right);
      }
      behaviours::PlanOutcome o = solve(p, &intuitive_, stats);
      if (!o.solved) {
        // Too close to the intuitive section to clear the neighbours: deviate as far as needed
        // (the neighbours' view of this robot is then off until the next period).
        p.intuitive = nullptr;
        o = solve(p, &intuitive_, stats);
      }
      const bool at_rest = turns_in_place() && from_.twist.v < kRest;
      if (!o.solved && !at_rest) {
        // No section keeps the separation within the limits (in a crowd, a neighbour's
        // intuitive section through where this robot is): the one that misses the least of it,
        // a penalty in the cost, rather than braking; the safety layer keeps them apart. (At
        // rest, a robot that turns on the spot takes a way out instead, below: a section into
        // the neighbour would only be held back.)
        p.soft_separation = true;
        o = solve(p, &intuitive_, stats);
      }
      if (o.solved) {
        next_ = o.section;
        stuck_ = 0;
      } else {
        // No section keeps clear of the neighbours from tau_{k+1}: brake now, not at tau_{k+1};
        // from rest, face a way out next period.
        brake_now(in);
        ++stats.failures;
        notices.push_back({"planner_fallback", "planned section: " + o.failure});
        if (at_rest) {
          ++stuck_;
          recover_ = true;
        }
      }
    } else if (!conflicts_.empty() && intuitive_.kind == Section::Kind::turn) {
      next_ = intuitive_;  // a turn in place keeps the robot where it is: no conflict to resolve
    } else if (intuitive_.kind == Section::Kind::spline) {
      stuck_ = 0;  // a section was found, and nothing is in its way
    }
  }
  // A neighbour that announces it brakes will do so (it is not a plan it may still change): if
  // what this robot executes runs into it, this robot brakes too, now, rather than at its next
  // planned step (robocoop's addition, docs/planning.md: the neighbours' intuitive sections,
  // which the planned step keeps clear of, do not say when one of them falls back).
  if (!braking_ && runs_into_braking(in)) {
    brake_now(in);
    notices.push_back({"planner_fallback", "a neighbour brakes in the way"});
  }
  return behaviours::reference_at(current_, in.now, in.estimate.theta);
}

void FlatnessNavigator::brake_now(const Inputs& in) {
  // Braking from where the reference is now (half a period sooner than at tau_{k+1}), and what
  // the robot broadcasts as its intention from here is the braking, not the intuitive section
  // the neighbours would go on expecting. A turn in place goes on: it ends at rest where it is,
  // and cutting it would drop the turn rate at once.
  const double Tc = timing_.strategy_period, brake = in.limits.a_max, turn_brake = in.limits.dw_max;
  if (current_.kind != Section::Kind::turn) {
    const Reference now_ref = behaviours::reference_at(current_, in.now, in.estimate.theta);
    current_ = behaviours::braking_section(now_ref, in.now, brake, next_start_ - in.now, turn_brake);
  }
  from_ = behaviours::reference_at(current_, next_start_, in.estimate.theta);
  next_ = behaviours::braking_section(from_, next_start_, brake, Tc, turn_brake);
  intuitive_ = next_;
  planned_ = true;
  braking_ = true;
}

bool FlatnessNavigator::runs_into_braking(const Inputs& in) const {
  constexpr int kChecks = 20;
  constexpr double kCloser = 0.01;  // m: already too close, it must not come closer than this
  // What the robot will execute: the current section, then the planned one. Before the planned
  // step, next_ is the intuitive section (obstacles only), which the planned step may still
  // take round the neighbour: it is not checked.
  const double until = planned_ ? in.now + timing_.horizon : next_start_;
  const auto at = [&](int k) { return in.now + (until - in.now) * k / kChecks; };
  // Where the robot will be at the check times: worked out once, for the first braking
  // neighbour, and shared by the others.
  std::array<Eigen::Vector2d, kChecks + 1> own;
  bool known = false;
  for (const NeighbourSection& n : in.neighbours) {
    if (n.section.kind != Section::Kind::braking) continue;
    if (!known) {
      for (int k = 0; k <= kChecks; ++k)
        own[static_cast<std::size_t>(k)] = behaviours::flat_at(at(k) < next_start_ ? current_ : next_, at(k)).z;
      known = true;
    }
    // Already closer than the two radii (as the planner allows, to get apart again): only
    // coming closer still counts.
    const double now_apart = (own[0] - behaviours::flat_at(n.section, in.now).z).norm();
    const double apart = std::min(config_.planning_radius() + n.radius, now_apart - kCloser);
    for (int k = 1; k <= kChecks; ++k)
      if ((own[static_cast<std::size_t>(k)] - behaviours::flat_at(n.section, at(k)).z).norm() < apart) return true;
  }
  return false;
}

std::optional<Eigen::Vector2d> FlatnessNavigator::way_out(const Inputs& in, const Eigen::Vector2d& at,
                                                          const Eigen::Vector2d& way) const {
  const double clearance = config_.planning_radius() + config_.flatness.safety_margin;
  const Eigen::Vector2d h(std::cos(from_.pose.theta), std::sin(from_.pose.theta));
  const std::optional<Eigen::Vector2d> to = unit_toward(at, way);
  if (!to) return std::nullopt;
  for (const behaviours::Obstacle& o : in.obstacles) {
    const behaviours::Distance d = behaviours::signed_distance_with_gradient(at, o);
    if (d.value >= clearance || h.dot(d.gradient) > -kFacing) continue;
    // The way on if it leads away from the obstacle, else along it on the way's side.
    return to->dot(d.gradient) >= 0.0 ? *to : across_on_the_way_side(d.gradient, *to);
  }
  return std::nullopt;
}

std::optional<Eigen::Vector2d> FlatnessNavigator::across(const Inputs& in,
                                                         const Eigen::Vector2d& at,
                                                         const Eigen::Vector2d& way) const {
  // The planned step asks the separation from what the start has, growing to the full one, and
  // from rest a section sets off forward: toward a neighbour in the way, none can keep it, and
  // two robots that braked face to face stood so for good. Across the line between them (on
  // the way's side; straight at it, to the right, as keep-right passes), the distance grows.
  const std::optional<Eigen::Vector2d> to = unit_toward(at, way);
  if (!to) return std::nullopt;
  for (const NeighbourSection& n : in.neighbours) {
    const Eigen::Vector2d zj = behaviours::flat_at(n.section, next_start_).z;
    const double apart = (zj - at).norm();
    if (apart < kEps ||
        apart >= config_.planning_radius() + n.radius + config_.flatness.neighbour_margin)
      continue;
    const Eigen::Vector2d away = (at - zj) / apart;
    if (to->dot(away) >= 0.0) continue;  // the way on leads away from it
    const Eigen::Vector2d later =
        behaviours::flat_at(n.section, next_start_ + timing_.strategy_period).z;
    if ((later - at).norm() > apart + kEps) continue;  // it draws away by itself
    return across_on_the_way_side(away, *to);
  }
  return std::nullopt;
}

double FlatnessNavigator::free_heading(const Inputs& in, const Eigen::Vector2d& at, const Eigen::Vector2d& way,
                                       int nth) const {
  constexpr int kSides = 7;            // candidates each side of the way, kStep apart
  constexpr double kStep = 0.3927;     // rad (22.5 degrees)
  constexpr double kProbe = 0.1;       // m between the points checked along a candidate
  const double R = config_.planning_radius();
  // How far a section from rest gets within the horizon, besides the robot's own size.
  const double length = R + std::min(1.0, 0.5 * in.limits.a_max * timing_.horizon * timing_.horizon);
  const double base = (way - at).norm() > kEps ? std::atan2(way.y() - at.y(), way.x() - at.x()) : from_.pose.theta;
  // The room a point leaves from everything near: the least of the distance to spare from each
  // thing, a thing already nearer than its clearance counting from where it is now.
  const auto room_at = [&](const Eigen::Vector2d& q) {
    double room = std::numeric_limits<double>::infinity();
    const auto consider = [&](double distance, double clearance, double now) {
      room = std::min(room, distance - std::min(clearance, now - 0.01));
    };
    for (const behaviours::Obstacle& o : in.obstacles)
      consider(behaviours::signed_distance(q, o), R + config_.flatness.safety_margin, behaviours::signed_distance(at, o));
    if (config_.bounds) {
      const auto& [lo, hi] = *config_.bounds;
      const double wall = std::min({q.x() - lo.x(), hi.x() - q.x(), q.y() - lo.y(), hi.y() - q.y()});
      const double now = std::min({at.x() - lo.x(), hi.x() - at.x(), at.y() - lo.y(), hi.y() - at.y()});
      consider(wall, R + config_.flatness.safety_margin, now);
    }
    for (const NeighbourSection& n : in.neighbours) {
      const Eigen::Vector2d zj = behaviours::flat_at(n.section, next_start_).z;
      consider((q - zj).norm(), R + n.radius + config_.flatness.neighbour_margin, (at - zj).norm());
    }
    return room;
  };
  std::vector<std::pair<double, double>> clear;  // heading, and the room along it
  double best = base, most = -std::numeric_limits<double>::infinity();
  for (int k = 0; k <= 2 * kSides + 1; ++k) {
    // 0, right, left, right twice as far, ... and last straight back.
    const double turn = k == 2 * kSides + 1 ? std::numbers::pi : (k + 1) / 2 * kStep * (k % 2 == 1 ? -1.0 : 1.0);
    const double heading = behaviours::wrap_angle(base + turn);
    // Not the heading it failed from.
    if (std::abs(behaviours::wrap_angle(heading - from_.pose.theta)) < 0.5 * kStep) continue;
    const Eigen::Vector2d dir(std::cos(heading), std::sin(heading));
    double room = std::numeric_limits<double>::infinity();
    for (double d = kProbe; d <= length + 1e-9; d += kProbe) room = std::min(room, room_at(at + d * dir));
    if (room >= 0.0) clear.emplace_back(heading, room);
    if (room > most) {
      most = room;
      best = heading;
    }
  }
  if (clear.empty()) return best;
  return clear[static_cast<std::size_t>(std::max(0, nth - 1)) % clear.size()].first;
}

bool FlatnessNavigator::final_toward(const Eigen::Vector2d& goal) const {
  if (current_.kind != Section::Kind::spline || !current_.rests_at_end || current_.end() <= next_start_) return false;
  return (behaviours::flat_at(current_, current_.end()).z - goal).norm() < 1e-6;
}

Section FlatnessNavigator::turn_toward(const Eigen::Vector2d& way) const {
  const double heading = std::atan2(way.y() - from_.pose.y, way.x() - from_.pose.x);
  return behaviours::turn_section(from_.pose, heading, next_start_, config_.limits.w_max, config_.limits.dw_max,
                                  timing_.strategy_period);
}

}  // namespace robocoop::agents
