// One robot's body through rosbridge; the header says what each reading means here and why.
#include "robocoop/environment/connectors/rosbridge_robot.hpp"

#include "robocoop/environment/connectors/frame_decoding.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <stdexcept>
#include <utility>
#include <variant>

namespace robocoop::environment::connectors {

namespace {

constexpr std::size_t kPollBytes = std::size_t{256} << 10;  // text handled per poll(), at most

using behaviours::Twist;
using behaviours::wrap_angle;

// Queue only the latest sensor message at rosbridge when the link is slow: an old reading is
// worth less than a new one. Swarm messages are each worth having: no queue, no throttle.
constexpr std::int64_t kSensorQueue = 1;
constexpr std::int64_t kSwarmQueue = 0;

// A new clock is adopted after this many consecutive messages on it (and `timeout` s): fewer
// could be one stray publisher's burst.
constexpr int kNewClockMessages = 3;

// How far odometry may run ahead of the last stamp plus the wall time since (header comment):
// seconds, more than any jitter, and 10 timeouts, so that a body 11 times faster than the wall
// (serve-sim --speed) passes any gap shorter than the watchdog's.
double future_tolerance(double timeout) {
  return std::max(1.0, 10.0 * timeout);
}

std::string seconds_text(double s) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.3g", s);
  return buffer;
}


double steady_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void check(const ConnectorConfig& c, const RosbridgeRobotSpec& s) {
  if (!(c.timeout > 0.0) || !std::isfinite(c.timeout))
    throw std::invalid_argument("RosbridgeRobot: connector timeout must be positive and finite");
  if (!(s.radio.range >= 0.0))
    throw std::invalid_argument("RosbridgeRobot: radio range must be >= 0");
  if (!(s.radio.loss >= 0.0 && s.radio.loss <= 1.0))
    throw std::invalid_argument("RosbridgeRobot: radio loss must be in [0, 1]");
  if (!(s.sensor_range >= 0.0) || !std::isfinite(s.sensor_range))
    throw std::invalid_argument("RosbridgeRobot: sensor range must be >= 0 and finite");
  if (s.max_inbox == 0) throw std::invalid_argument("RosbridgeRobot: max_inbox must be positive");
}

}  // namespace

std::string clock_text(double t) {
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%.3f", t);
  return buffer;
}

RosbridgeRobot::RosbridgeRobot(std::string url, ConnectorConfig config, RosbridgeRobotSpec spec)
    : config_(std::move(config)),
      spec_(std::move(spec)),
      loss_rng_(Rng::stream(spec_.radio.seed, spec_.index, Purpose::radio)) {
  check(config_, spec_);
  const std::string& ns = config_.ns.empty() ? spec_.id : config_.ns;
  topics_ = robot_topics(config_, ns, spec_.landmarks);

  // Two readings on one topic could not be told apart: a configuration error, said at once.
  const auto route = [this](const std::string& topic, Route r) {
    if (!routes_.emplace(topic, r).second)
      throw std::invalid_argument("RosbridgeRobot: topic '" + topic +
                                  "' is subscribed for two readings");
  };
  route(topics_.odom, {TopicKind::odometry});
  route(topics_.scan, {TopicKind::scan});
  route(topics_.compass, {TopicKind::compass});
  for (std::size_t k = 0; k < topics_.bearings.size(); ++k)
    route(topics_.bearings[k], {TopicKind::bearing, static_cast<std::uint32_t>(k)});
  route(topics_.swarm, {TopicKind::swarm});
  bearings_.resize(topics_.bearings.size());

  if (spec_.world) map_.emplace(spec_.world->bounds, spec_.world->obstacles);

  LinkLimits limits;
  limits.max_frame_bytes = config_.max_frame_bytes;
  limits.max_queue = config_.max_queue;
  const Backoff backoff{config_.backoff_initial, config_.backoff_max, 2.0};
  // The greeting goes to the client's constructor, so it precedes everything on the first
  // connection as on every later one.
  client_ = std::make_unique<WebSocketClient>(std::move(url), limits, backoff, greeting());
  client_->set_frame_hook(decode_frames_on_arrival(false));  // handle() needs only the frame
}

RosbridgeRobot::~RosbridgeRobot() = default;

std::vector<std::string> RosbridgeRobot::greeting() const {
  const RosVersion ros = config_.ros;
  const std::string float64 = ros_type(kFloat64Type, ros);
  std::vector<std::string> frames;
  frames.push_back(encode(Advertise{topics_.cmd_vel, command_type(config_), {}}));
  frames.push_back(encode(Advertise{topics_.swarm, ros_type(kStringType, ros), {}}));
  const auto subscribe = [&](const std::string& topic, std::string type, std::int64_t queue) {
    Subscribe s;
    s.topic = topic;
    s.type = std::move(type);
    s.queue_length = queue;
    frames.push_back(encode(s));
  };
  subscribe(topics_.odom, ros_type(kOdometryType, ros), kSensorQueue);
  subscribe(topics_.scan, ros_type(kLaserScanType, ros), kSensorQueue);
  subscribe(topics_.compass, float64, kSensorQueue);
  for (const std::string& topic : topics_.bearings) subscribe(topic, float64, kSensorQueue);
  subscribe(topics_.swarm, ros_type(kStringType, ros), kSwarmQueue);
  return frames;
}

double RosbridgeRobot::now() const {
  return spec_.clock ? spec_.clock() : steady_seconds();
}

bool RosbridgeRobot::connected() const {
  return client_->connected();
}

void RosbridgeRobot::poll() {
  // A bounded share of what is queued per call, so that a flood of frames cannot hold the
  // control loop (the rest waits for the next call); the clock is read after decoding each
  // frame, so that the watchdog sees time spent here.
  double t = now();
  for (Incoming& in : client_->drain(kPollBytes)) {
    t = now();
    switch (in.kind) {
      case Incoming::Kind::opened:
        link_up_ = true;
        // The greeting has gone first; then stop the body, whatever the last agent told it.
        if (stale_) publish_command({}, t);
        break;
      case Incoming::Kind::closed:
        link_up_ = false;
        if (has_odometry_ && !stale_) go_stale("link down: " + in.text, t);
        forget_readings();  // stale already or not: nothing from before the drop is current
        break;
      case Incoming::Kind::message:
        handle(in, t);
        break;
    }
  }
  watch(now());
}

void RosbridgeRobot::handle(Incoming& in, double t) {
  Frame frame = frame_of(in);
  if (std::holds_alternative<DecodeError>(frame)) {
    ++counters_.bad_frames;
    return;
  }
  Publish* publish = std::get_if<Publish>(&frame);
  const auto route = publish ? routes_.find(publish->topic) : routes_.end();
  if (route == routes_.end()) {
    ++counters_.ignored_frames;  // rosbridge status messages, other topics, ...
    return;
  }
  const nlohmann::json& msg = publish->msg;
  switch (route->second.kind) {
    case TopicKind::odometry:
      on_odometry(msg, t);
      break;
    case TopicKind::scan: {
      Decoded<RangeScan> scan = decode_laser_scan(msg);
      if (auto* s = std::get_if<RangeScan>(&scan)) {
        s->stamp += offset_;  // the run clock, as every stamp in the measurements
        scan_ = std::move(*s);
        scan_is_new_ = true;
        ++counters_.scans;
      } else {
        ++counters_.bad_scan;
      }
      break;
    }
    case TopicKind::compass: {
      const Decoded<double> value = decode_float64(msg);
      if (const double* v = std::get_if<double>(&value))
        compass_ = wrap_angle(*v);
      else
        ++counters_.bad_compass;
      break;
    }
    case TopicKind::bearing: {
      const Decoded<double> value = decode_float64(msg);
      if (const double* v = std::get_if<double>(&value))
        bearings_[route->second.landmark] = wrap_angle(*v);  // the latest since the last read
      else
        ++counters_.bad_bearing;
      break;
    }
    case TopicKind::swarm:
      on_swarm(msg);
      break;
  }
}

void RosbridgeRobot::on_odometry(const nlohmann::json& msg, double t) {
  const Decoded<OdometryMessage> decoded = decode_odometry(msg);
  const auto* odom = std::get_if<OdometryMessage>(&decoded);
  if (!odom) {
    ++counters_.bad_odometry;
    return;
  }
  // Not on the body's clock: a replay, a reordered or forged message, or a clock that jumped.
  // Taking it would move the robot's clock, and it proves nothing about the body being alive
  // now, unless it is a new clock that has replaced the old one (adopt_new_clock).
  if (has_odometry_ && !plausible_after(odom->stamp, t, last_stamp_, last_odom_wall_) &&
      !adopt_new_clock(odom->stamp, t)) {
    ++(odom->stamp > last_stamp_ ? counters_.future_odometry : counters_.old_odometry);
    return;
  }
  candidates_dropped_.clear();  // the clock is alive: what was dropped was not consecutive
  const bool first = !has_odometry_;
  has_odometry_ = true;
  last_stamp_ = odom->stamp;
  pose_ = odom->pose;
  odom_twist_ = odom->twist;
  last_odom_wall_ = t;
  ++counters_.odometry;
  if (stale_ && link_up_) {
    stale_ = false;
    if (!first) {
      ++counters_.resumes;
      events_.push_back({clock(), "connector_resumed",
                         "fresh odometry after " + seconds_text(t - stale_since_) + " s stopped"});
    }
  }
}

bool RosbridgeRobot::plausible_after(double stamp, double t, double last, double last_wall) const {
  return stamp > last &&
         stamp - last <= std::max(t - last_wall, 0.0) + future_tolerance(config_.timeout);
}

bool RosbridgeRobot::adopt_new_clock(double stamp, double t) {
  // Several candidates, each extended only by the stamps that follow it: a stray message (or
  // a second publisher) interleaved with a restarted clock starts a candidate of its own
  // rather than resetting the real one's count. When all are taken, the one extended longest
  // ago makes room.
  Candidate* fit = nullptr;
  for (Candidate& c : candidates_dropped_)
    if (plausible_after(stamp, t, c.last_stamp, c.last_wall)) {
      fit = &c;
      break;
    }
  if (fit) {
    ++fit->count;
    fit->last_stamp = stamp;
    fit->last_wall = t;
  } else {
    if (candidates_dropped_.size() == kMaxClockCandidates) {
      candidates_dropped_.erase(std::min_element(
          candidates_dropped_.begin(), candidates_dropped_.end(),
          [](const Candidate& a, const Candidate& b) { return a.last_wall < b.last_wall; }));
    }
    candidates_dropped_.push_back(Candidate{stamp, t, stamp, t, 1});
    fit = &candidates_dropped_.back();
  }
  const Candidate c = *fit;
  // The new clock has held for a while, and the old one has stopped.
  if (c.count < kNewClockMessages || t - c.first_wall < config_.timeout ||
      t - last_odom_wall_ <= config_.timeout)
    return false;
  // The old clock stopped for longer than the timeout: the watchdog's stop, had it not run yet.
  if (!stale_) watch(t);
  // The run clock goes on from where it was, plus the wall time the body was silent, plus the
  // new clock's time since its first message (candidates have increasing stamps: it advances).
  const double before = clock();
  offset_ = before + std::max(c.first_wall - last_odom_wall_, 0.0) - c.first_stamp;
  ++counters_.clock_resets;
  const double jump = c.first_stamp - last_stamp_;
  events_.push_back({stamp + offset_, "connector_clock_reset",
                     "odometry stamp " + clock_text(last_stamp_) + ", then " +
                         clock_text(c.first_stamp) + " (" + (jump < 0.0 ? "back " : "ahead ") +
                         seconds_text(std::abs(jump)) + " s) and on for " +
                         std::to_string(c.count) + " messages over " +
                         seconds_text(t - c.first_wall) + " s: a new clock; run clock " +
                         clock_text(before) + " goes on at " + clock_text(stamp + offset_)});
  return true;
}

void RosbridgeRobot::on_swarm(const nlohmann::json& msg) {
  Decoded<SwarmMessage> decoded = decode_swarm_message(msg);
  auto* message = std::get_if<SwarmMessage>(&decoded);
  if (!message) {
    ++counters_.bad_swarm;
    return;
  }
  if (message->sender == spec_.index) {
    ++counters_.swarm_own;  // rosbridge echoes what we publish on a topic we subscribe to
    return;
  }
  // Without its own pose the robot cannot tell the distance: the message is kept.
  if (has_odometry_ && std::isfinite(spec_.radio.range) &&
      std::hypot(message->pose.x - pose_.x, message->pose.y - pose_.y) > spec_.radio.range) {
    ++counters_.swarm_out_of_range;
    return;
  }
  if (spec_.radio.loss > 0.0 && loss_rng_.bernoulli(spec_.radio.loss)) {
    ++counters_.swarm_lost;
    return;
  }
  if (inbox_.size() >= spec_.max_inbox) {
    inbox_.pop_front();
    ++counters_.swarm_overflow;
  }
  message->stamp += offset_;  // the body's clock on the wire, the run clock for the blocks
  inbox_.push_back(std::move(*message));
  ++counters_.swarm_delivered;
}

void RosbridgeRobot::watch(double t) {
  // Before the first odometry the robot is stale already (waiting), without an event.
  if (has_odometry_ && !stale_) {
    if (!link_up_)
      go_stale("link down", t);
    else if (t - last_odom_wall_ > config_.timeout)
      go_stale("no odometry for " + seconds_text(t - last_odom_wall_) + " s (timeout " +
                   seconds_text(config_.timeout) + " s)",
               t);
  }
  // Stopped, again: one zero command could be lost past rosbridge (a best-effort ROS topic).
  if (stale_ && link_up_ && t - last_command_wall_ >= config_.timeout) publish_command({}, t);
}

void RosbridgeRobot::go_stale(const std::string& why, double t) {
  stale_ = true;
  stale_since_ = t;
  ++counters_.timeouts;
  events_.push_back({clock(), "connector_timeout", why});
  forget_readings();
  if (link_up_) publish_command({}, t);
}

void RosbridgeRobot::forget_readings() {
  compass_.reset();
  for (std::optional<double>& b : bearings_) b.reset();
  scan_is_new_ = false;  // the last scan stays, as before, but not as new
}

void RosbridgeRobot::publish_command(const Twist& command, double t) {
  last_command_wall_ = t;
  nlohmann::json msg = config_.twist_stamped
                           ? encode_twist_stamped({std::nullopt, "base_link", command}, config_.ros)
                           : encode_twist(command);
  client_->send(encode(Publish{topics_.cmd_vel, std::move(msg), std::nullopt}));
}

const Measurements& RosbridgeRobot::read() {
  poll();
  m_.time = has_odometry_ ? clock() : 0.0;
  m_.odometry =
      has_odometry_ ? OdometryReading{clock(), odom_twist_.v, odom_twist_.w} : OdometryReading{};
  m_.compass = compass_;
  m_.bearings.clear();
  for (std::size_t k = 0; k < bearings_.size(); ++k) {
    if (bearings_[k]) m_.bearings.push_back({static_cast<std::uint32_t>(k), *bearings_[k]});
    bearings_[k].reset();
  }
  if (scan_is_new_) std::swap(m_.scan, scan_);
  m_.scan_is_new = scan_is_new_;
  scan_is_new_ = false;

  m_.obstacles.clear();
  const Vec2 origin(pose_.x, pose_.y);
  if (map_ && has_odometry_ && origin.allFinite()) {
    const double reach = spec_.sensor_range > 0.0 ? spec_.sensor_range : m_.scan.range_max;
    map_->shapes_within(origin, reach, candidates_, m_.obstacles);
  }
  m_.ground_truth = has_odometry_ ? std::optional(pose_) : std::nullopt;
  m_.inbox.assign(std::make_move_iterator(inbox_.begin()), std::make_move_iterator(inbox_.end()));
  inbox_.clear();
  return m_;
}

void RosbridgeRobot::write(const Twist& command) {
  // Draining here too keeps the watchdog current when the blocks took long since read(); the
  // readings it takes wait for the next read().
  poll();
  const bool finite = std::isfinite(command.v) && std::isfinite(command.w);
  publish_command(stale_ || !finite ? Twist{} : command, now());
}

void RosbridgeRobot::broadcast(const SwarmMessage& message) {
  SwarmMessage out = message;
  out.sender = spec_.index;
  out.stamp -= offset_;  // the run clock back to the body's, which the fleet shares
  client_->send(encode(Publish{topics_.swarm, encode_swarm_message(out), std::nullopt}));
}

std::vector<ConnectorEvent> RosbridgeRobot::take_events() {
  return std::exchange(events_, {});
}

RosbridgeRobotStats RosbridgeRobot::stats() const {
  RosbridgeRobotStats s = counters_;
  s.link = client_->stats();
  return s;
}

}  // namespace robocoop::environment::connectors
