#include "robocoop/agents/robot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "robocoop/behaviours/actuation/differential_drive.hpp"
#include "robocoop/behaviours/models/unicycle.hpp"
#include "robocoop/behaviours/planning/guide.hpp"
#include "robocoop/behaviours/tracking/formation.hpp"
#include "robocoop/behaviours/tracking/kanayama.hpp"

namespace robocoop::agents {

using behaviours::Pose2;
using behaviours::Twist;

namespace {

// A neighbour's state is brought forward from its stamp at most this long: past that,
// extrapolating its last input says more about the model than about the neighbour.
constexpr double kMaxExtrapolation = 1.0;
// A scan point this close to a neighbour's predicted boundary is taken to be on it (m): the
// scan is up to one scan period old and the prediction is not exact.
constexpr double kNeighbourMatch = 0.15;
// A follower's pursuit this close to its slot hands over to tracking the slot itself (m).
constexpr double kSlotCapture = 0.05;
// Odometry below this (m/s and rad/s) is a robot at rest.
constexpr double kAtRest = 0.01;

bool finite(const Twist& u) {
  return std::isfinite(u.v) && std::isfinite(u.w);
}

// The wheels' (u, omega) as the odometry reads them, if it has read them and they are numbers.
std::optional<Twist> odometry_of(const environment::Measurements& m) {
  const Twist u{m.odometry.u, m.odometry.w};
  if (m.odometry.stamp < 0.0 || !finite(u)) return std::nullopt;
  return u;
}

// The mean of a period's two readings: the input over the period, for a reading at each end.
Twist over_period(const Twist& before, const Twist& now) {
  return {0.5 * (now.v + before.v), 0.5 * (now.w + before.w)};
}

// The bearing of landmark `index` this period; not a number when it was not measured.
double bearing_of(const environment::Measurements& m, std::uint32_t index) {
  for (const environment::BearingReading& b : m.bearings)
    if (b.landmark == index) return b.alpha;
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

Robot::Robot(std::uint32_t index, const RobotConfig& config, const RobotTask& task,
             const RobotTiming& timing, std::unique_ptr<StrategyBlock> strategy)
    : index_(index),
      config_(config),
      task_(task),
      timing_(timing),
      reactive_(config.reactive, config.limits),
      sliding_mode_(config.sliding_mode, config.kanayama),
      safety_(config, timing.control_dt),
      strategy_(std::move(strategy)),
      energy_(config.energy),
      battery_(config.battery) {
  // Followers hold their slot with the reactive pursuit, whatever the planner.
  if (config.planner == PlannerMethod::flatness && !task.follower())
    navigator_.emplace(config, timing, task.planner_faults, task.fault_seed);
  if (config.localisation == LocalisationMethod::mono_landmark) {
    mono_.emplace(config.landmark.position, config.landmark.mono);
    behaviours::LandmarkSeekParams seek = config.landmark.seek;
    seek.turns_in_place = !config.car_like;
    seek_.emplace(seek);
  }
}

const behaviours::Section& Robot::executing_section() const {
  static const behaviours::Section none;
  return navigator_ ? navigator_->executing() : none;
}

void Robot::control(environment::RobotIO& io) {
  const environment::Measurements& m = io.read();
  const double now = m.time;
  if (!localise(m)) {
    telemetry_.command = actuate(unlocalised(m));
    io.write(telemetry_.command);
    return;
  }
  if (!started_) {
    reactive_.reset(telemetry_.estimate);
    start_ = {telemetry_.estimate.x, telemetry_.estimate.y};
    started_ = true;
    next_strategy_ = next_broadcast_ = now;
  }
  // What the wheels did over the period that ended, as the encoders say (the command, without
  // odometry): the sliding mode attributes to disturbances only what acts beyond the wheels.
  const Twist wheels = odometry_of(m).value_or(telemetry_.command);
  // The motion over the period, from the pose estimates: what the robot tells its neighbours
  // it is doing, disturbances included (the command is not: it carries their compensation).
  // Only a broadcast reads it (send(), on the same condition).
  if (now >= next_broadcast_ - 1e-9)
    motion_ = has_last_estimate_ && now > last_time_
                  ? behaviours::twist_between(last_estimate_, telemetry_.estimate, now - last_time_)
                  : telemetry_.command;
  last_estimate_ = telemetry_.estimate;
  last_time_ = now;
  has_last_estimate_ = true;
  realised_ = over_period(last_wheels_, wheels);
  last_wheels_ = wheels;
  receive(m);
  perceive(m);
  if (now >= next_strategy_ - 1e-9) {
    decide(now);
    next_strategy_ += timing_.strategy_period;
  }
  Twist wanted;
  telemetry_.holding = strategy_state_.holding;
  if (!telemetry_.holding && plan(now)) {
    wanted = track();
  } else {
    sliding_mode_.reset();  // a new sliding phase when it moves again
  }
  telemetry_.command = actuate(make_safe(wanted, now));
  io.write(telemetry_.command);
  // The robot's own account of its energy, from what it commands, drains its battery.
  const double before = energy_.joules();
  energy_.add(telemetry_.command, timing_.control_dt);
  battery_.drain(energy_.joules() - before, timing_.control_dt);
  send(io, now);
}

bool Robot::localise(const environment::Measurements& m) {
  switch (config_.localisation) {
    case LocalisationMethod::odometry:
      // Dead reckoning from the true start (the baseline): exact unicycle steps with the mean
      // of each period's two odometry readings; the estimate drifts with the odometry's noise
      // and with what the wheels do not see (disturbances).
      if (!dead_reckoning_ && task_.start) dead_reckoning_ = *task_.start;
      if (const std::optional<Twist> now = odometry_of(m); dead_reckoning_ && now) {
        if (last_odometry_)
          dead_reckoning_ = behaviours::integrate_unicycle(
              *dead_reckoning_, over_period(*last_odometry_, *now), timing_.control_dt);
        last_odometry_ = now;
      }
      telemetry_.has_estimate = dead_reckoning_.has_value();
      if (dead_reckoning_) telemetry_.estimate = *dead_reckoning_;
      break;
    case LocalisationMethod::mono_landmark:
      return localise_on_landmark(m);
    case LocalisationMethod::ekf_bearing: {
      // The EKF baseline, from the true start like dead reckoning, with the same sensors as
      // mono-landmark; its odometry input is the mean of the period's two readings.
      if (!ekf_ && task_.start)
        ekf_.emplace(config_.landmark.position, *task_.start, config_.landmark.ekf);
      if (!ekf_) break;
      constexpr double nan = std::numeric_limits<double>::quiet_NaN();
      behaviours::LandmarkSighting s{nan, nan, m.compass.value_or(nan),
                                     bearing_of(m, config_.landmark.landmark)};
      if (const std::optional<Twist> now = odometry_of(m)) {
        const Twist mean = over_period(last_odometry_.value_or(*now), *now);
        s.u = mean.v;
        s.omega = mean.w;
        last_odometry_ = now;
      }
      ekf_->step(s);
      telemetry_.has_estimate = true;
      telemetry_.estimate = ekf_->estimate();
      break;
    }
    case LocalisationMethod::ground_truth:
      // A pose that is not finite is no estimate at all: the robot then brakes.
      telemetry_.has_estimate = m.ground_truth && std::isfinite(m.ground_truth->x) &&
                                std::isfinite(m.ground_truth->y) &&
                                std::isfinite(m.ground_truth->theta);
      if (telemetry_.has_estimate) telemetry_.estimate = *m.ground_truth;
      break;
  }
  return telemetry_.has_estimate;
}

bool Robot::localise_on_landmark(const environment::Measurements& m) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  // A measurement that did not arrive is not a number: the localiser treats the period as
  // singular, holding its estimate.
  behaviours::LandmarkSighting s{nan, nan, m.compass.value_or(nan),
                                 bearing_of(m, config_.landmark.landmark)};
  if (const std::optional<Twist> u = odometry_of(m)) {
    s.u = u->v;
    s.omega = u->w;
  }
  const behaviours::MonoLandmarkStep step = mono_->step(s);
  if (step.became_singular && step.estimate)
    events_.push_back({m.time, "localisation_singular", -1,
                       "u sin(alpha) ~ 0 (stopped, or moving along the line of sight): the "
                       "estimate is held and propagated with odometry"});
  telemetry_.has_estimate = step.estimate.has_value();
  if (step.estimate) telemetry_.estimate = *step.estimate;
  // The blocks act on the estimate only once it has settled and the robot has then come to
  // rest (a planner starts from rest, not from the seeking circle); from then on it is there.
  if (!settled_ && telemetry_.has_estimate &&
      mono_->position_std() <= config_.landmark.settle_std) {
    events_.push_back({m.time, "localisation_settled", -1,
                       "position std " + std::to_string(mono_->position_std()) + " m"});
    settled_ = true;
  }
  if (settled_ && !ready_) {
    const std::optional<Twist> u = odometry_of(m);
    ready_ = u && std::abs(u->v) <= kAtRest && std::abs(u->w) <= kAtRest;
  }
  return ready_;
}

Twist Robot::unlocalised(const environment::Measurements& m) {
  // Without a pose estimate no block can act safely: brake within the limits, unless moving
  // is how the estimate comes (Theorem 1 needs u sin(alpha) != 0).
  if (!seek_ || settled_) return Twist{};
  const environment::RangeScan& scan = m.scan;
  const bool blocked = behaviours::blocked_ahead(scan.ranges, scan.angle_min, scan.angle_increment,
                                                 config_.radius + config_.landmark.seek.clearance,
                                                 config_.landmark.seek.ahead);
  return seek_->command(bearing_of(m, config_.landmark.landmark), blocked, config_.limits);
}

void Robot::receive(const environment::Measurements& m) {
  for (const environment::SwarmMessage& msg : m.inbox) {
    neighbours_.receive({msg.sender, msg.leader, msg.stamp, msg.pose, msg.twist, msg.radius,
                         msg.satisfaction, msg.fulfilment});
    if (navigator_ && msg.intuitive.valid()) keep_section(msg);
  }
  // Forgetting is checked once per broadcast period: the timeout is several of them.
  if (m.time < next_expiry_ - 1e-9) return;
  next_expiry_ = m.time + config_.broadcast_period;
  neighbours_.expire(m.time, config_.neighbour_timeout, [&](const behaviours::NeighbourState& lost) {
    std::erase_if(sections_, [&](const NeighbourSection& s) { return s.id == lost.id; });
    safety_.lost(lost);
    events_.push_back({m.time, "comm_break", static_cast<int>(lost.id),
                       "no message for longer than the timeout"});
  });
  // The neighbours that may matter to the planner before the next check: those that could be
  // within reach by then, given how fast they and this robot move. Planning then looks at
  // these few only, not the whole table, every control period.
  const double horizon = config_.broadcast_period;
  const Eigen::Vector2d here(telemetry_.estimate.x, telemetry_.estimate.y);
  nearby_.clear();
  for (const behaviours::NeighbourState& n : neighbours_.all()) {
    const double age = std::clamp(m.time + horizon - n.stamp, 0.0, kMaxExtrapolation);
    const double r = reach(n, age) + config_.limits.v_max * horizon;
    if ((Eigen::Vector2d(n.pose.x, n.pose.y) - here).squaredNorm() <= r * r)
      nearby_.push_back(n.id);
  }
}

double Robot::reach(const behaviours::NeighbourState& n, double age) const {
  return config_.reactive.influence + config_.radius + n.radius + kNeighbourMatch +
         config_.reactive.leash + std::abs(n.twist.v) * age;
}

void Robot::keep_section(const environment::SwarmMessage& msg) {
  // Only the sections that may conflict are kept: within d_sec + 2 v_max T_p (and, to stay
  // connected, the radio range) of this robot, with room for both to move meanwhile.
  const double v = config_.limits.v_max;
  double reach = config_.planning_radius() + msg.radius + 2.0 * v * timing_.horizon +
                 2.0 * v * timing_.strategy_period;
  if (config_.keep_connected)
    reach = std::max(reach, config_.comm_range + 2.0 * v * timing_.horizon);
  const Eigen::Vector2d d(msg.pose.x - telemetry_.estimate.x, msg.pose.y - telemetry_.estimate.y);
  auto it = std::find_if(sections_.begin(), sections_.end(),
                         [&](const NeighbourSection& s) { return s.id == msg.sender; });
  if (d.norm() > reach) {
    if (it != sections_.end()) sections_.erase(it);
    return;
  }
  if (it == sections_.end()) {
    sections_.push_back({msg.sender, msg.radius, msg.intuitive});
  } else {
    it->radius = msg.radius;
    it->section = msg.intuitive;
  }
}

void Robot::perceive(const environment::Measurements& m) {
  if (!m.scan_is_new) return;
  // A known map: the file's obstacles around the robot (the simulator looks them up within the
  // sensor's reach). Without one, what the scan shows, below.
  if (config_.perception.map_known) obstacles_ = m.obstacles;
  last_ranges_.assign(m.scan.ranges.begin(), m.scan.ranges.end());
  range_max_ = m.scan.range_max;
  scan_angle_min_ = m.scan.angle_min;
  scan_angle_increment_ = m.scan.angle_increment;
  // Scan points in the world frame, placed with the pose estimate of the moment of the scan.
  const environment::RangeScan& scan = m.scan;
  const Pose2& p = telemetry_.estimate;
  obstacle_points_.clear();
  // Beam directions turned beam after beam, as the scan lays them out.
  Eigen::Vector2d dir(std::cos(p.theta + scan.angle_min), std::sin(p.theta + scan.angle_min));
  const double ci = std::cos(scan.angle_increment), si = std::sin(scan.angle_increment);
  for (std::size_t k = 0; k < scan.ranges.size();
       ++k, dir = Eigen::Vector2d(ci * dir.x() - si * dir.y(), si * dir.x() + ci * dir.y())) {
    const double r = scan.ranges[k];
    if (!(r < scan.range_max)) continue;
    obstacle_points_.emplace_back(p.x + r * dir.x(), p.y + r * dir.y());
  }
  if (!config_.perception.map_known) perceive_obstacles(m);
}

void Robot::perceive_obstacles(const environment::Measurements& m) {
  // The returns on a neighbour, where its messages place it now, are the neighbour's: the
  // planner keeps clear of it through its messages. They are taken out of the scan (as misses)
  // before the rest is turned into obstacles.
  const environment::RangeScan& scan = m.scan;
  neighbour_discs_.clear();
  for (const behaviours::NeighbourState& n : neighbours_.all()) {
    const double age = std::clamp(m.time - n.stamp, 0.0, kMaxExtrapolation);
    const Pose2 q = behaviours::integrate_unicycle(n.pose, n.twist, age);
    neighbour_discs_.push_back({{q.x, q.y}, n.radius + kNeighbourMatch});
  }
  masked_ranges_.assign(scan.ranges.begin(), scan.ranges.end());
  const Pose2& p = telemetry_.estimate;
  for (std::size_t k = 0; k < masked_ranges_.size() && !neighbour_discs_.empty(); ++k) {
    const double r = masked_ranges_[k];
    if (!(r < scan.range_max)) continue;
    const double a = p.theta + scan.angle_min + static_cast<double>(k) * scan.angle_increment;
    const Eigen::Vector2d hit(p.x + r * std::cos(a), p.y + r * std::sin(a));
    for (const behaviours::Disc& d : neighbour_discs_)
      if ((hit - d.center).norm() <= d.radius) masked_ranges_[k] = scan.range_max;
  }
  neighbour_discs_.clear();  // plan() fills it afresh
  const behaviours::ScanView view{
      scan.angle_min, scan.angle_increment, scan.range_max, masked_ranges_,
      behaviours::is_full_circle(masked_ranges_.size(), scan.angle_increment)};
  obstacles_ = behaviours::obstacles_from_scan(view, p, config_.perception.scan);
}

void Robot::decide(double now) {
  if (!strategy_) {
    // No strategy block: the goal until reached (then hold), or the configured leader.
    if (task_.goal && !strategy_state_.holding) {
      const Eigen::Vector2d at(telemetry_.estimate.x, telemetry_.estimate.y);
      strategy_state_.holding = (*task_.goal - at).norm() <= config_.goal_tolerance;
    }
    strategy_state_.leader = task_.leader;
    return;
  }
  StrategyInput in;
  in.now = now;
  in.self = index_;
  in.estimate = telemetry_.estimate;
  in.radius = config_.radius;
  in.goal_tolerance = config_.goal_tolerance;
  in.goal = task_.goal;
  in.start = start_;
  in.configured_leader = task_.leader;
  in.follow_nearest = task_.follow_nearest;
  in.neighbours = neighbours_.all();
  in.ranges = last_ranges_;
  in.range_max = range_max_;
  in.scan_angle_min = scan_angle_min_;
  in.scan_angle_increment = scan_angle_increment_;
  in.v_max = config_.limits.v_max;
  if (task_.goal) {
    // The way round what is known, as the planner aims (so that a robot going round a wall
    // counts as progressing, and its way, not the wall, is what it finds blocked).
    const std::vector<Eigen::Vector2d> way = behaviours::guide_path(
        config_.guide({telemetry_.estimate.x, telemetry_.estimate.y}, *task_.goal, obstacles_));
    if (way.size() >= 2) {
      double length = 0.0;
      for (std::size_t k = 1; k < way.size(); ++k) length += (way[k] - way[k - 1]).norm();
      in.way_next = way[1];
      in.way_length = length;
    }
  }
  in.battery_level = battery_.level();
  in.battery_low = battery_.low();
  strategy_events_.clear();
  strategy_->tick(in, strategy_state_, decisions_, strategy_events_);
  for (StrategyEvent& e : strategy_events_)
    events_.push_back({now, std::move(e.kind), e.other, std::move(e.detail)});
  if (strategy_state_.cost != applied_cost_) {
    // The energy cost: a gentler, slower reference (docs/strategy.md).
    behaviours::MotionLimits lim = config_.limits;
    if (strategy_state_.cost == CostMode::energy) {
      lim.v_max *= config_.energy_speed;
      lim.a_max *= config_.energy_acceleration;
    }
    reactive_.set_limits(lim);
    applied_cost_ = strategy_state_.cost;
  }
}

bool Robot::plan(double now) {
  if (navigator_) {
    FlatnessNavigator::Inputs in;
    in.now = now;
    in.estimate = telemetry_.estimate;
    in.objective = strategy_state_.waypoint ? strategy_state_.waypoint : task_.goal;
    if (!strategy_state_.waypoint)
      in.goal_heading = task_.goal_heading;  // not at an intermediate objective
    in.cost =
        strategy_state_.cost == CostMode::energy ? behaviours::PlannerCost::energy : config_.cost;
    in.limits = config_.limits;
    in.obstacles = obstacles_;
    in.neighbours = sections_;
    notices_.clear();
    telemetry_.reference = navigator_->step(in, notices_, planner_stats_);
    telemetry_.has_reference = true;
    for (FlatnessNavigator::Notice& n : notices_)
      events_.push_back({now, std::move(n.kind), -1, std::move(n.detail)});
    return true;
  }
  behaviours::ReactiveInput in;
  if (task_.follower()) {
    // A follower pursues its slot, computed from the state of the leader the strategy chose,
    // as last received; without one it has nothing to do.
    const behaviours::NeighbourState* leader =
        strategy_state_.leader ? neighbours_.find(*strategy_state_.leader) : nullptr;
    if (!leader) {
      telemetry_.has_reference = false;
      return false;
    }
    in.target = behaviours::formation_slot({leader->pose, leader->twist, leader->stamp},
                                           task_.offset, now, kMaxExtrapolation);
  }
  // Neighbours where their messages place them now. The scan sees them too: scan points on a
  // known neighbour are its, not an obstacle's, and are left to the neighbour's disc.
  neighbour_discs_.clear();
  std::size_t ignored = 0;
  const Eigen::Vector2d here(telemetry_.estimate.x, telemetry_.estimate.y);
  for (std::uint32_t id : nearby_) {
    const behaviours::NeighbourState* found = neighbours_.find(id);
    if (!found) continue;  // forgotten since
    const behaviours::NeighbourState& n = *found;
    // Only neighbours that can matter now are brought forward: within the planner's
    // influence (and the scan's matching margin) of the robot, allowing for how far the
    // neighbour may have gone since its message.
    const double age = std::clamp(now - n.stamp, 0.0, kMaxExtrapolation);
    const double r = reach(n, age);
    if ((Eigen::Vector2d(n.pose.x, n.pose.y) - here).squaredNorm() > r * r) continue;

    const Pose2 p = behaviours::integrate_unicycle(n.pose, n.twist, age);
    neighbour_discs_.push_back({{p.x, p.y}, n.radius});
    // A robot's own followers keep clear of it; reacting to them too would couple the two
    // into an oscillation. They go last, and are dropped below.
    if (n.leader == static_cast<std::int32_t>(index_)) {
      std::swap(neighbour_discs_.back(), neighbour_discs_[neighbour_discs_.size() - 1 - ignored]);
      ++ignored;
    }
  }
  free_points_.clear();
  for (const Eigen::Vector2d& q : obstacle_points_) {
    const bool on_neighbour = std::any_of(
        neighbour_discs_.begin(), neighbour_discs_.end(), [&](const behaviours::Disc& d) {
          return (q - d.center).norm() <= d.radius + kNeighbourMatch;
        });
    if (!on_neighbour) free_points_.push_back(q);
  }
  neighbour_discs_.resize(neighbour_discs_.size() - ignored);
  in.robot = telemetry_.estimate;
  in.radius = config_.radius;
  // The objective: the intermediate one while cooperating, else the goal.
  in.goal = strategy_state_.waypoint ? strategy_state_.waypoint : task_.goal;
  in.goal_tolerance = config_.goal_tolerance;
  in.obstacle_points = free_points_;
  in.neighbours = neighbour_discs_;
  telemetry_.has_reference = true;
  if (in.target) {
    // Nothing near the slot: the follower tracks the slot itself, with its feedforward from
    // the leader's motion; the field takes over from it when something comes near, and hands
    // back once its pursuit has caught up with the slot.
    const Eigen::Vector2d slot(in.target->pose.x, in.target->pose.y);
    const Pose2& r = reactive_.reference().pose;
    const bool caught_up = (Eigen::Vector2d(r.x, r.y) - slot).norm() <= kSlotCapture;
    on_slot_ = (on_slot_ || caught_up) && !behaviours::repelled_at(slot, in, config_.reactive);
    if (on_slot_) {
      reactive_.follow(*in.target);
      telemetry_.reference = *in.target;
      return true;
    }
  }
  telemetry_.reference = reactive_.step(in, timing_.control_dt);
  return true;
}

Twist Robot::track() {
  switch (config_.tracker) {
    case TrackerMethod::kanayama:
      return behaviours::kanayama_control(telemetry_.estimate, telemetry_.reference,
                                          config_.kanayama);
    case TrackerMethod::sliding_mode:
      return sliding_mode_.control(telemetry_.estimate, telemetry_.reference, realised_,
                                   config_.limits, timing_.control_dt);
  }
  return {};
}

Twist Robot::make_safe(const Twist& wanted, double now) {
  SafetyBlock::Inputs in;
  in.now = now;
  in.estimate = telemetry_.estimate;
  in.position_error = position_error();
  in.nominal = finite(wanted) ? wanted : Twist{};
  in.previous = telemetry_.command;
  in.neighbours = neighbours_.all();
  in.obstacles = obstacles_;
  SafetyBlock::Outcome out = safety_.filter(in);
  if (out.stop_began)
    events_.push_back({now, "safety_stop", out.other, std::move(out.detail)});
  return out.command;
}

double Robot::position_error() const {
  switch (config_.localisation) {
    case LocalisationMethod::mono_landmark:
      return mono_ ? 2.0 * mono_->position_std() : 0.0;
    case LocalisationMethod::ekf_bearing:
      if (!ekf_) return 0.0;
      return 2.0 * std::sqrt(std::max(0.0, ekf_->covariance()(0, 0) + ekf_->covariance()(1, 1)));
    default:
      return 0.0;
  }
}

Twist Robot::actuate(const Twist& wanted) const {
  // Within the limits, reachable from the last command in one period, and within what the
  // wheels can do; anything not finite becomes a brake.
  const Twist safe = finite(wanted) ? wanted : Twist{};
  const Twist limited =
      behaviours::limit_twist(safe, telemetry_.command, config_.limits, timing_.control_dt);
  // A car turns at most kappa_max |v| (its steering limit), and not at all at rest: the
  // tracker's (unicycle) command is made drivable by its turn rate alone, so that the speed
  // along the reference is kept. A car has no differential-drive wheels to saturate.
  if (config_.car_like) return behaviours::limit_curvature(limited, *config_.car_like);
  return behaviours::saturate_to_wheels(limited, config_.wheels);
}

void Robot::send(environment::RobotIO& io, double now) {
  if (now < next_broadcast_ - 1e-9) return;
  next_broadcast_ += config_.broadcast_period;
  environment::SwarmMessage msg;
  msg.sender = index_;
  msg.stamp = now;
  msg.pose = telemetry_.estimate;
  msg.twist = motion_;
  msg.radius = config_.radius;
  // Whom it follows: its configured leader from the start, else the one its strategy chose.
  const std::optional<std::uint32_t> leader = task_.leader ? task_.leader : strategy_state_.leader;
  msg.leader = task_.follower() && leader ? static_cast<std::int32_t>(*leader) : -1;

  if (navigator_) msg.intuitive = navigator_->intuitive();
  msg.satisfaction = strategy_state_.shared_satisfaction;
  msg.fulfilment = strategy_state_.shared_fulfilment;
  io.broadcast(msg);
}

}  // namespace robocoop::agents
