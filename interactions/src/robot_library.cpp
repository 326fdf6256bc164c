#include "robocoop/interactions/robot_library.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <string>

#include "robocoop/behaviours/strategy/satisfaction.hpp"
#include "robocoop/interactions/robot_view.hpp"

namespace robocoop::interactions {

using engine::AgentId;
using engine::kNone;

namespace {

RobotView& view(engine::World& w) {
  return static_cast<RobotView&>(w);
}

// The primitives. `self` runs the primitive, `other` is the interaction's other side. The
// robot (agent 0) knows its own state; of a neighbour it knows only what it broadcast, so
// primitives about a neighbour's own goal are false for it.

bool more_satisfied(engine::World& w, AgentId self, AgentId other) {
  return other != kNone && view(w).satisfaction(self) > view(w).satisfaction(other);
}

bool satisfaction_gain_above_threshold(engine::World& w, AgentId self, AgentId other) {
  RobotView& v = view(w);
  return other != kNone &&
         v.satisfaction(other) - v.satisfaction(self) > v.params().thresholds.satisfaction;
}

// A_{i/j} = f_iA(i/j) - f_iA(i/i): robot i's fulfilment at j's position, less at its own.
double fulfilment_gain(RobotView& v, AgentId self, AgentId other) {
  return v.own_fulfilment_at(v.position(other)) - v.own_fulfilment_at(v.position(self));
}

bool fulfilment_better_at_target(engine::World& w, AgentId self, AgentId other) {
  RobotView& v = view(w);
  return v.is_self(self) && other != kNone && v.in().goal && fulfilment_gain(v, self, other) > 0.0;
}

bool fulfilment_gain_above_threshold(engine::World& w, AgentId self, AgentId other) {
  RobotView& v = view(w);
  return v.is_self(self) && other != kNone && v.in().goal &&
         fulfilment_gain(v, self, other) > v.params().thresholds.fulfilment;
}

bool goal_reached(engine::World& w, AgentId self, AgentId) {
  RobotView& v = view(w);
  return v.is_self(self) && v.in().goal &&
         (v.position(self) - *v.in().goal).norm() <= v.in().goal_tolerance;
}

bool has_goal(engine::World& w, AgentId self, AgentId) {
  return view(w).is_self(self) && view(w).in().goal.has_value();
}

bool holding(engine::World& w, AgentId self, AgentId) {
  return view(w).is_self(self) && view(w).state().holding;
}

bool following(engine::World& w, AgentId self, AgentId) {
  RobotView& v = view(w);
  if (v.is_self(self)) return v.in().configured_leader.has_value() || v.in().follow_nearest;
  return v.other(self).leader >= 0;
}

// The leader of a view agent as the robot knows it (-1: none).
std::int32_t leader_of(RobotView& v, AgentId id) {
  if (!v.is_self(id)) return v.other(id).leader;
  return v.state().leader ? static_cast<std::int32_t>(*v.state().leader) : -1;
}

// Whether `self` follows `other`, directly or through a chain of followers, as far as the
// robot can tell from its own state and its neighbours' broadcasts.
bool follows(engine::World& w, AgentId self, AgentId other) {
  RobotView& v = view(w);
  if (other == kNone) return false;
  const auto target = static_cast<std::int32_t>(v.agent_of(other));
  std::int32_t at = leader_of(v, self);
  for (std::size_t steps = 0; at >= 0 && steps <= v.others().size(); ++steps) {
    if (at == target) return true;
    if (static_cast<std::uint32_t>(at) == v.in().self) {
      at = leader_of(v, RobotView::kSelf);
      continue;
    }
    const auto next = std::find_if(
        v.others().begin(), v.others().end(),
        [&](const RobotView::Other& o) { return o.agent == static_cast<std::uint32_t>(at); });
    if (next == v.others().end()) return false;
    at = next->leader;
  }
  return false;
}

// Whether the robot may take `other` as its leader: the configured one, or, under the
// local-leader rule, any robot that does not follow it, directly or not (no cycles).
bool may_follow(engine::World& w, AgentId self, AgentId other) {
  RobotView& v = view(w);
  if (!v.is_self(self) || other == kNone) return false;
  if (v.in().configured_leader) return *v.in().configured_leader == v.agent_of(other);
  return v.in().follow_nearest && !follows(w, other, self);
}

bool cooperating(engine::World& w, AgentId self, AgentId) {
  return view(w).is_self(self) && view(w).state().waypoint.has_value();
}

bool waypoint_reached(engine::World& w, AgentId self, AgentId) {
  RobotView& v = view(w);
  // A way round a deadlock is short: it is reached within the robot's radius.
  const double tolerance = v.state().waypoint_kind == agents::StrategyState::Detour::cooperation
                               ? v.params().waypoint_tolerance
                               : std::min(v.params().waypoint_tolerance, v.in().radius);
  return cooperating(w, self, kNone) && (v.position(self) - *v.state().waypoint).norm() <= tolerance;
}

bool cooperation_timed_out(engine::World& w, AgentId self, AgentId) {
  RobotView& v = view(w);
  return cooperating(w, self, kNone) &&
         v.in().now - v.state().waypoint_since >= v.params().cooperation_timeout;
}

bool battery_low(engine::World& w, AgentId self, AgentId) {
  return view(w).is_self(self) && view(w).in().battery_low;
}

bool saving_energy(engine::World& w, AgentId self, AgentId) {
  return view(w).is_self(self) && view(w).state().cost == agents::CostMode::energy;
}

// ---- progress and deadlocks (docs/strategy.md) ---------------------------------------------

// Beyond both radii, how near a neighbour or an obstacle in the way counts as blocking: three
// radii, at least half a metre.
double block_reach(RobotView& v) {
  return std::max(0.5, 3.0 * v.in().radius);
}

// Toward the goal: the next point of the robot's way round the obstacles it knows, else the
// goal itself.
std::optional<Eigen::Vector2d> way_on(RobotView& v) {
  if (v.in().way_next) return v.in().way_next;
  return v.in().goal;
}

// The way the robot wants to go now: toward its intermediate objective, else its way on.
std::optional<Eigen::Vector2d> objective_of(RobotView& v) {
  if (v.state().waypoint) return v.state().waypoint;
  return way_on(v);
}

// How far the goal is: along that way, else straight.
double distance_to_goal(RobotView& v) {
  if (v.in().way_length) return *v.in().way_length;
  return (v.position(RobotView::kSelf) - *v.in().goal).norm();
}

// Whether `at` lies within 60 degrees of the robot's way, within `reach`.
bool ahead(RobotView& v, const Eigen::Vector2d& at, double reach) {
  const std::optional<Eigen::Vector2d> to = objective_of(v);
  const Eigen::Vector2d here = v.position(RobotView::kSelf);
  if (!to || (*to - here).norm() < 1e-9) return false;
  const Eigen::Vector2d d = at - here;
  if (d.norm() > reach || d.norm() < 1e-9) return false;
  return d.normalized().dot((*to - here).normalized()) >= 0.5;
}

void track_progress(engine::World& w, AgentId self, std::span<const AgentId>) {
  RobotView& v = view(w);
  if (!v.is_self(self)) return;
  agents::StrategyState& s = v.state();
  const double now = v.in().now;
  // No judgement while there is no goal to make for, or an intermediate objective is pursued.
  if (!v.in().goal || s.holding || s.waypoint) {
    s.nearest = std::numeric_limits<double>::infinity();
    s.nearest_since = now;
    return;
  }
  const double d = distance_to_goal(v);
  const double step = v.params().stall_speed * v.in().v_max * v.params().stall_window;
  if (d < s.nearest - step || !std::isfinite(s.nearest)) {
    const bool again = std::isfinite(s.nearest);
    s.nearest = d;
    s.nearest_since = now;
    if (again && s.deadlocked) {
      s.deadlocked = false;
      v.events().push_back({"deadlock_resolved", -1, "on its way again"});
    }
  }
}

bool stalled(engine::World& w, AgentId self, AgentId) {
  RobotView& v = view(w);
  return v.is_self(self) && v.in().goal && !v.state().holding && !v.state().waypoint &&
         (v.position(self) - *v.in().goal).norm() > v.in().goal_tolerance &&
         v.in().now - v.state().nearest_since >= v.params().stall_window;
}

bool in_the_way(engine::World& w, AgentId self, AgentId other) {
  RobotView& v = view(w);
  if (!v.is_self(self) || other == kNone) return false;
  return ahead(v, v.position(other), v.in().radius + v.other(other).radius + block_reach(v));
}

bool blocked(engine::World& w, AgentId self, AgentId) {
  RobotView& v = view(w);
  if (!v.is_self(self)) return false;
  for (std::size_t k = 0; k < v.others().size(); ++k)
    if (in_the_way(w, self, static_cast<AgentId>(k + 1))) return true;
  const std::optional<Eigen::Vector2d> to = objective_of(v);
  if (!to) return false;
  const Eigen::Vector2d d = *to - v.position(self);
  return behaviours::scan_blocked(v.surroundings(), std::atan2(d.y(), d.x()), 0.5,
                                  v.in().radius + block_reach(v));
}

// Who goes first where two block each other: the one nearer its goal (the higher f_A, as
// broadcast), then the lower id.
bool has_right_of_way(engine::World& w, AgentId self, AgentId other) {
  RobotView& v = view(w);
  if (other == kNone) return false;
  constexpr double kTie = 0.05;
  const double mine = v.fulfilment(self), theirs = v.fulfilment(other);
  if (std::abs(mine - theirs) > kTie) return mine > theirs;
  return v.agent_of(self) < v.agent_of(other);
}

// Where the right-hand rule sends the robot: beside it, to the right of its way (then half
// right, then back right), two radii and some over.
std::optional<Eigen::Vector2d> sidestep_point(RobotView& v) {
  const std::optional<Eigen::Vector2d> to = way_on(v);
  if (!to) return std::nullopt;
  const Eigen::Vector2d d = *to - v.position(RobotView::kSelf);
  constexpr double kQuarter = 0.5 * std::numbers::pi;
  static constexpr double kTurns[] = {-kQuarter, -0.5 * kQuarter, -1.5 * kQuarter};
  return behaviours::first_free(v.surroundings(), std::atan2(d.y(), d.x()), kTurns,
                                2.0 * v.in().radius + 0.3, 0.1);
}

bool right_side_free(engine::World& w, AgentId self, AgentId) {
  RobotView& v = view(w);
  return v.is_self(self) && sidestep_point(v).has_value();
}

void take_detour(RobotView& v, const Eigen::Vector2d& to, agents::StrategyState::Detour kind,
                 std::optional<std::uint32_t> about, const std::string& detail) {
  agents::StrategyState& s = v.state();
  s.waypoint = to;
  s.waypoint_from = about;
  s.waypoint_since = v.in().now;
  s.waypoint_kind = kind;
  s.deadlocked = true;
  v.events().push_back({"deadlock_detected", about ? static_cast<int>(*about) : -1, detail});
}

void sidestep_right(engine::World& w, AgentId self, std::span<const AgentId>) {
  RobotView& v = view(w);
  if (!v.is_self(self)) return;
  const std::optional<Eigen::Vector2d> q = sidestep_point(v);
  if (!q) return;
  char detail[96];
  std::snprintf(detail, sizeof detail, "stalled: a way round on the right, %.2f %.2f", q->x(), q->y());
  take_detour(v, *q, agents::StrategyState::Detour::sidestep, std::nullopt, detail);
}

void give_way(engine::World& w, AgentId self, std::span<const AgentId> targets) {
  RobotView& v = view(w);
  if (!v.is_self(self) || targets.empty()) return;
  const AgentId t = targets.front();
  const Eigen::Vector2d away = v.position(self) - v.position(t);
  static constexpr double kTurns[] = {0.0, -0.6, 0.6, -1.2, 1.2};
  const double back = 2.0 * (v.in().radius + v.other(t).radius) + 0.5;
  // Back from the neighbour, or, with no room behind, where it is: it waits.
  const Eigen::Vector2d q = behaviours::first_free(v.surroundings(), std::atan2(away.y(), away.x()), kTurns,
                                                   back, 0.1)
                                .value_or(v.position(self));
  take_detour(v, q, agents::StrategyState::Detour::give_way, v.agent_of(t), "stalled: giving way");
}

// A free point beside a better-placed neighbour, never its own position: around it (both radii
// and some over from its centre, every 45 degrees), the free one where the robot's own f_A is
// highest, if that is more than the robot has where it is.
std::optional<Eigen::Vector2d> free_point_beside(RobotView& v, AgentId t) {
  if (t == kNone || v.is_self(t) || !v.in().goal) return std::nullopt;
  const Eigen::Vector2d c = v.position(t);
  const double ring = v.in().radius + v.other(t).radius + 0.3;
  const behaviours::Surroundings around = v.surroundings();
  std::optional<Eigen::Vector2d> best;
  double most = v.own_fulfilment_at(v.position(RobotView::kSelf));
  for (int k = 0; k < 8; ++k) {
    const double a = 0.25 * std::numbers::pi * k;
    const Eigen::Vector2d q = c + ring * Eigen::Vector2d(std::cos(a), std::sin(a));
    const double f = v.own_fulfilment_at(q);
    if (f > most + 1e-9 && behaviours::is_free(around, q, 0.1)) {
      most = f;
      best = q;
    }
  }
  return best;
}

bool free_point_beside_target(engine::World& w, AgentId self, AgentId other) {
  RobotView& v = view(w);
  return v.is_self(self) && free_point_beside(v, other).has_value();
}

void adopt_free_point_beside_target(engine::World& w, AgentId self, std::span<const AgentId> targets) {
  RobotView& v = view(w);
  if (!v.is_self(self) || targets.empty()) return;
  const std::optional<Eigen::Vector2d> q = free_point_beside(v, targets.front());
  if (!q) return;
  agents::StrategyState& s = v.state();
  s.waypoint = *q;
  s.waypoint_from = v.agent_of(targets.front());
  s.waypoint_since = v.in().now;
  s.waypoint_kind = agents::StrategyState::Detour::cooperation;
  char detail[96];
  std::snprintf(detail, sizeof detail, "waypoint %.2f %.2f (beside it)", q->x(), q->y());
  v.events().push_back({"cooperation_start", static_cast<int>(*s.waypoint_from), detail});
}

double satisfaction_of(engine::World& w, AgentId self, AgentId) {
  return view(w).satisfaction(self);
}
double fulfilment_of(engine::World& w, AgentId self, AgentId) {
  return view(w).fulfilment(self);
}
double closeness(engine::World& w, AgentId self, AgentId other) {
  RobotView& v = view(w);
  return other == kNone ? 0.0 : -(v.position(self) - v.position(other)).norm();
}

// The local-leader rule's choice, run by a candidate leader about the robot: closeness, with a
// bonus of kLeaderStickiness metres for the robot's current leader, so that two robots at
// nearly the same distance do not take turns.
constexpr double kLeaderStickiness = 0.5;
double leadership(engine::World& w, AgentId self, AgentId other) {
  RobotView& v = view(w);
  if (other == kNone) return 0.0;
  const auto& current = v.state().leader;
  const bool is_current =
      v.is_self(other) && current && !v.is_self(self) && v.agent_of(self) == *current;
  return closeness(w, self, other) + (is_current ? kLeaderStickiness : 0.0);
}

void update_position_belief(engine::World& w, AgentId self, std::span<const AgentId>) {
  RobotView& v = view(w);
  if (v.is_self(self)) v.state().fulfilment = v.own_fulfilment_at(v.position(self));
}

void update_free_space(engine::World& w, AgentId self, std::span<const AgentId>) {
  RobotView& v = view(w);
  if (!v.is_self(self)) return;
  std::vector<Eigen::Vector2d> around;
  for (const RobotView::Other& o : v.others()) around.push_back(o.position);
  v.state().satisfaction =
      behaviours::satisfaction(v.in().ranges, v.position(self), around, v.params().satisfaction);
}

void share_strategy_values(engine::World& w, AgentId self, std::span<const AgentId>) {
  RobotView& v = view(w);
  if (!v.is_self(self)) return;
  v.state().shared_satisfaction = v.state().satisfaction;
  v.state().shared_fulfilment = v.state().fulfilment;
}

void adopt_waypoint_at_target(engine::World& w, AgentId self, std::span<const AgentId> targets) {
  RobotView& v = view(w);
  if (!v.is_self(self) || targets.empty()) return;
  // The neighbour's last known position becomes the intermediate objective (seed §5).
  agents::StrategyState& s = v.state();
  s.waypoint = v.position(targets.front());
  s.waypoint_from = v.agent_of(targets.front());
  s.waypoint_since = v.in().now;
  s.waypoint_kind = agents::StrategyState::Detour::cooperation;
  char detail[96];
  std::snprintf(detail, sizeof detail, "waypoint %.2f %.2f", s.waypoint->x(), s.waypoint->y());
  v.events().push_back({"cooperation_start", static_cast<int>(*s.waypoint_from), detail});
}

void end_cooperation(engine::World& w, AgentId self, std::span<const AgentId>) {
  RobotView& v = view(w);
  agents::StrategyState& s = v.state();
  if (!v.is_self(self) || !s.waypoint) return;
  const bool reached = waypoint_reached(w, self, kNone);
  // A way round a deadlock ends without an event: deadlock_resolved comes with progress.
  if (s.waypoint_kind == agents::StrategyState::Detour::cooperation)
    v.events().push_back({"cooperation_end",
                          s.waypoint_from ? static_cast<int>(*s.waypoint_from) : -1,
                          reached ? "reached" : "timeout"});
  s.waypoint.reset();
  s.waypoint_from.reset();
  s.waypoint_kind = agents::StrategyState::Detour::cooperation;
}

void follow_target(engine::World& w, AgentId self, std::span<const AgentId> targets) {
  RobotView& v = view(w);
  if (v.is_self(self) && !targets.empty()) v.state().leader = v.agent_of(targets.front());
}

void save_energy(engine::World& w, AgentId self, std::span<const AgentId>) {
  RobotView& v = view(w);
  if (!v.is_self(self)) return;
  v.state().cost = agents::CostMode::energy;
  char detail[64];
  std::snprintf(detail, sizeof detail, "battery at %.0f %%", 100.0 * v.in().battery_level);
  v.events().push_back({"energy_saving", -1, detail});
}

void hold_position(engine::World& w, AgentId self, std::span<const AgentId>) {
  RobotView& v = view(w);
  if (!v.is_self(self)) return;
  v.state().holding = true;
  v.state().waypoint.reset();
}

}  // namespace

const std::vector<PrimitiveDoc>& robot_primitives() {
  static const std::vector<PrimitiveDoc> docs = {
      {"goal-reached?", "perception", "the robot is within its goal tolerance of its goal"},
      {"has-goal?", "perception", "the robot has a goal of its own"},
      {"holding?", "perception", "the robot holds still at its goal"},
      {"following?", "perception",
       "the robot is a follower (configured leader, or `leader: nearest`); of a neighbour: it "
       "follows someone"},
      {"follows?", "perception", "self follows other, directly or through others"},
      {"may-follow?", "perception",
       "other may be the robot's leader: its configured leader, or (local-leader rule) any robot "
       "not following it, directly or through others"},

      {"cooperating?", "perception", "the robot pursues an intermediate objective"},
      {"waypoint-reached?", "perception",
       "the intermediate objective is within waypoint_tolerance"},
      {"cooperation-timed-out?", "perception",
       "the intermediate objective is older than cooperation_timeout"},
      {"more-satisfied?", "perception", "f_S(self) > f_S(other)"},
      {"satisfaction-gain-above-threshold?", "perception",
       "S = f_S(other) - f_S(self) > threshold_s"},
      {"fulfilment-better-at-target?", "perception",
       "A = f_A(self at other's position) - f_A(self) > 0"},
      {"fulfilment-gain-above-threshold?", "perception", "A > threshold_a"},
      {"stalled?", "perception",
       "no nearer to the goal by stall_speed v_max stall_window in the last stall_window, away "
       "from it, without an intermediate objective"},
      {"blocked?", "perception",
       "a neighbour, or the scan, shows something within three radii (at least 0.5 m) beyond the "
       "robot's own, within 60 degrees (the scan: 30) of its way"},
      {"in-the-way?", "perception", "other is within both radii and three of the robot's radii, within 60 degrees of its way"},
      {"has-right-of-way?", "perception",
       "self goes first: its f_A is higher by more than 0.05, or as high and its id lower"},
      {"right-side-free?", "perception",
       "a free point two radii and 0.3 m to the right of the way to the goal (or half right, or back right)"},
      {"free-point-beside-target?", "perception",
       "a free point beside other (both radii and 0.3 m from it) where f_A is higher than the robot's"},
      {"battery-low?", "perception", "the battery is below its low level"},
      {"saving-energy?", "perception", "the planner's cost is energy"},
      {"satisfaction", "reporter", "f_S of self (a neighbour's as broadcast)"},
      {"fulfilment", "reporter", "f_A of self (a neighbour's as broadcast)"},
      {"closeness", "reporter", "minus the distance between self and other"},
      {"leadership", "reporter",
       "closeness, plus 0.5 m for the robot's current leader (the local-leader rule, without "
       "flapping)"},
      {"update-position-belief", "action", "f_A from the pose estimate"},
      {"update-free-space", "action", "f_S from the range scan and the neighbours"},
      {"track-progress", "action", "remember how near the goal the robot has come, and since when (for stalled?)"},
      {"sidestep-right", "action",
       "the free point to the right of the way becomes the intermediate objective (event deadlock_detected)"},
      {"give-way", "action",
       "a free point back from the target (or, with none, where the robot is) becomes the "
       "intermediate objective: the robot gives way (event deadlock_detected)"},
      {"adopt-free-point-beside-target", "action",
       "the free point beside the target becomes the intermediate objective (event cooperation_start)"},
      {"share-strategy-values", "action", "broadcast f_S and f_A from now on"},
      {"adopt-waypoint-at-target", "action",
       "the target's last known position becomes the intermediate objective (event "
       "cooperation_start)"},
      {"end-cooperation", "action", "drop the intermediate objective (event cooperation_end)"},
      {"follow-target", "action", "the target becomes the robot's leader"},
      {"save-energy", "action", "the planner's cost becomes energy (event energy_saving)"},
      {"hold-position", "action", "stop and stay: the goal is reached"},
  };
  return docs;
}

engine::Family robot_family(const std::string& name) {
  engine::Family f(name);
  f.perception("goal-reached?", goal_reached)
      .perception("has-goal?", has_goal)
      .perception("holding?", holding)
      .perception("following?", following)
      .perception("follows?", follows)
      .perception("may-follow?", may_follow)
      .perception("cooperating?", cooperating)
      .perception("waypoint-reached?", waypoint_reached)
      .perception("cooperation-timed-out?", cooperation_timed_out)
      .perception("more-satisfied?", more_satisfied)
      .perception("satisfaction-gain-above-threshold?", satisfaction_gain_above_threshold)
      .perception("fulfilment-better-at-target?", fulfilment_better_at_target)
      .perception("fulfilment-gain-above-threshold?", fulfilment_gain_above_threshold)
      .perception("stalled?", stalled)
      .perception("blocked?", blocked)
      .perception("in-the-way?", in_the_way)
      .perception("has-right-of-way?", has_right_of_way)
      .perception("right-side-free?", right_side_free)
      .perception("free-point-beside-target?", free_point_beside_target)
      .perception("battery-low?", battery_low)
      .perception("saving-energy?", saving_energy)
      .reporter("satisfaction", satisfaction_of)
      .reporter("fulfilment", fulfilment_of)
      .reporter("closeness", closeness)
      .reporter("leadership", leadership)
      .action("update-position-belief", update_position_belief)
      .action("update-free-space", update_free_space)
      .action("track-progress", track_progress)
      .action("sidestep-right", sidestep_right)
      .action("give-way", give_way)
      .action("adopt-free-point-beside-target", adopt_free_point_beside_target)
      .action("share-strategy-values", share_strategy_values)
      .action("adopt-waypoint-at-target", adopt_waypoint_at_target)
      .action("end-cooperation", end_cooperation)
      .action("follow-target", follow_target)
      .action("save-energy", save_energy)
      .action("hold-position", hold_position);
  return f;
}

}  // namespace robocoop::interactions
