// Scenario files (DESIGN.md §6): reading, validation, defaults, group expansion.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <unordered_map>

#include <filesystem>

#include "config_reader.hpp"
#include "ioda_yaml.hpp"
#include "robocoop/environment/obstacle_map.hpp"
#include "robocoop/environment/random.hpp"
#include "robocoop/environment/robot_grid.hpp"
#include "robocoop/experiments/default_strategy.hpp"
#include "robocoop/experiments/scenario.hpp"
#include "robocoop/interactions/robot_library.hpp"

namespace robocoop::experiments {

using config::MapReader;
using config::Node;
using config::non_negative;
using config::positive;
using Eigen::Vector2d;

namespace {

constexpr long long kMaxRobots = 1'000'000;
constexpr const char* kNearest = "nearest";        // `leader: nearest`, the local-leader rule
constexpr std::string_view kCarLike = "car-like";  // `model: car-like`

// A key written where it means nothing (a car's key on a unicycle, or the reverse): an error
// where it is, saying what it applies to.
void reject_key(MapReader& r, std::string_view key, std::string_view applies_to) {
  if (r.present(key))
    r.error(key, "'" + config::join_path(r.path(), key) + "' applies only to " +
                     std::string(applies_to));
}

constexpr std::string_view kCarOnly = "a car-like family (model: car-like)";

// A whole number of `unit`s in `value`, or nullopt when it is not one.
std::optional<std::uint64_t> whole_multiple(double value, double unit) {
  const double k = std::round(value / unit);
  if (k < 1.0 || std::abs(k * unit - value) > 1e-9 * std::max(1.0, value)) return std::nullopt;
  return static_cast<std::uint64_t>(k);
}

nlohmann::json to_json(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Sequence: {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& item : n) a.push_back(to_json(item));
      return a;
    }
    case YAML::NodeType::Map: {
      nlohmann::json o = nlohmann::json::object();
      for (const auto& kv : n) o[kv.first.Scalar()] = to_json(kv.second);
      return o;
    }
    case YAML::NodeType::Scalar: {
      const std::string& s = n.Scalar();
      if (n.Tag() != "!") {  // unquoted: a number or a boolean if it reads as one
        try {
          std::size_t used = 0;
          const double x = std::stod(s, &used);
          if (used == s.size() && std::isfinite(x)) return x;
        } catch (const std::exception&) {
        }
        if (s == "true" || s == "false") return s == "true";
      }
      return s;
    }
    default:
      return nullptr;
  }
}

// ---- sections ------------------------------------------------------------------------------

Timing read_timing(MapReader r) {
  Timing t;
  t.physics_dt = r.number("physics_dt", t.physics_dt, positive(), "physics step, s");
  t.control_dt =
      r.number("control_dt", t.control_dt, positive(), "tracking and actuator period, s");
  t.strategy_period = r.number("strategy_period", t.strategy_period, positive(),
                               "strategy and planning update period T_c (one IODA tick), s");
  t.horizon = r.number("horizon", t.horizon, positive(), "planning horizon T_p, s");
  // Cross checks are reported where the user wrote one of the settings involved.
  const auto fail = [&](std::initializer_list<std::string_view> keys, std::string message) {
    r.context().diag.error(r.where_given(keys), std::move(message));
  };
  const auto seconds = [](double s) { return config::format_number(s) + " s"; };
  if (auto k = whole_multiple(t.control_dt, t.physics_dt)) {
    t.control_steps = *k;
    if (auto m = whole_multiple(t.strategy_period, t.control_dt)) {
      t.strategy_steps = *m * t.control_steps;
    } else {
      fail({"strategy_period", "control_dt"},
           "'timing.strategy_period' (" + seconds(t.strategy_period) +
               ") must be a whole multiple of timing.control_dt (" + seconds(t.control_dt) + ")");
    }
  } else {
    fail({"control_dt", "physics_dt"}, "'timing.control_dt' (" + seconds(t.control_dt) +
                                           ") must be a whole multiple of timing.physics_dt (" +
                                           seconds(t.physics_dt) + ")");
  }
  if (t.horizon < t.strategy_period)
    fail({"horizon", "strategy_period"}, "'timing.horizon' (" + seconds(t.horizon) +
                                             ") must be at least timing.strategy_period (" +
                                             seconds(t.strategy_period) + ")");
  r.finish();
  return t;
}

environment::Box read_bounds(MapReader r) {
  const Vector2d lo = r.point("min", Vector2d(-50, -50), "lower-left corner [x, y], m");
  const Vector2d hi = r.point("max", Vector2d(50, 50), "upper-right corner [x, y], m");
  if (!(hi.x() > lo.x() && hi.y() > lo.y()))
    r.error("max", "'world.bounds.max' must lie above and right of world.bounds.min");
  r.finish();
  return {lo, hi};
}

std::optional<environment::Polygon> read_polygon(MapReader& r) {
  r.note_raw("polygon", "list of [x, y] vertices",
             "polygon vertices in order, m (instead of circle)", false);
  const Node n = r.raw("polygon");
  if (!n.yaml.IsSequence()) {
    r.error("polygon",
            "'polygon' must be a list of vertices [x, y], got " + config::describe(n.yaml));
    return std::nullopt;
  }
  environment::Polygon poly;
  for (std::size_t i = 0; i < n.yaml.size(); ++i) {
    const YAML::Node v = n.yaml[i];
    double x = 0.0, y = 0.0;
    bool ok = v.IsSequence() && v.size() == 2;
    if (ok) {
      try {
        x = v[0].as<double>();
        y = v[1].as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok || !std::isfinite(x) || !std::isfinite(y)) {
      r.context().diag.error(Node{v, n.origin}.where(),
                             "a polygon vertex must be [x, y], two finite numbers");
      return std::nullopt;
    }
    poly.vertices.emplace_back(x, y);
  }
  if (const std::string problem = environment::polygon_problem(poly); !problem.empty()) {
    r.error("polygon", "invalid polygon: " + problem);
    return std::nullopt;
  }
  return poly;
}

void read_obstacle(MapReader r, environment::WorldSpec& world, std::set<std::string>& ids) {
  auto id = r.text("id", "unique name of the obstacle", true);
  if (id && !ids.insert(*id).second) r.error("id", "duplicate obstacle id '" + *id + "'");
  const bool circle = r.present("circle");
  const bool polygon = r.present("polygon");
  std::optional<environment::Obstacle> obstacle;
  if (circle == polygon) {
    r.error_here("an obstacle is either a 'circle' or a 'polygon'");
    r.raw("circle");
    r.raw("polygon");
  } else if (circle) {
    MapReader c = r.map("circle");
    auto center = c.point("center", "centre [x, y], m", true);
    auto radius = c.number("radius", positive(), "radius, m", true);
    c.finish();
    if (center && radius)
      obstacle = environment::Obstacle{id.value_or(""), environment::Circle{*center, *radius}};
  } else if (auto poly = read_polygon(r)) {
    obstacle = environment::Obstacle{id.value_or(""), std::move(*poly)};
  }
  r.finish();
  if (id && obstacle) world.obstacles.push_back(std::move(*obstacle));
}

void read_landmark(MapReader r, environment::WorldSpec& world, std::set<std::string>& ids) {
  auto id = r.text("id", "unique name of the landmark", true);
  auto p = r.numbers("position", {2, 3}, config::any(), "[x, y] or [x, y, height], m", true);
  r.finish();
  if (!id || !p) return;
  if (!ids.insert(*id).second) r.error("id", "duplicate landmark id '" + *id + "'");
  world.landmarks.push_back(
      {*id, Eigen::Vector3d((*p)[0], (*p)[1], p->size() == 3 ? (*p)[2] : 0.0)});
}

environment::WorldSpec read_world(MapReader r, bool& map_known) {
  environment::WorldSpec world;
  world.bounds = read_bounds(r.map("bounds"));
  map_known = r.choice("map", "known", {"known", "unknown"},
                       "whether the robots know the obstacles of this file (known) or only "
                       "what their range scans show them (unknown; docs/perception.md)") == "known";
  std::set<std::string> ids;
  const auto obstacles = config::list_items(r, "obstacles", false);
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const std::string name = config::item_name(obstacles[i], i);
    read_obstacle(
        MapReader(r.context(), obstacles[i], "world.obstacles." + name, "world.obstacles.<id>"),
        world, ids);
  }
  std::set<std::string> landmark_ids;
  const auto landmarks = config::list_items(r, "landmarks", false);
  for (std::size_t i = 0; i < landmarks.size(); ++i) {
    const std::string name = config::item_name(landmarks[i], i);
    read_landmark(
        MapReader(r.context(), landmarks[i], "world.landmarks." + name, "world.landmarks.<id>"),
        world, landmark_ids);
  }
  r.finish();
  return world;
}

environment::RadioConfig read_radio(MapReader r) {
  environment::RadioConfig c;
  c.range = r.number("range", c.range, positive(), "radio range R_com, m");
  c.latency = r.number("latency", c.latency, non_negative(), "delivery delay, s");
  c.loss = r.number("loss", c.loss, config::between(0.0, 1.0),
                    "probability that a recipient misses a message");
  r.finish();
  return c;
}

void read_sensors(MapReader r, FamilySpec& f, const Timing& timing) {
  environment::SensorConfig& s = f.sensors;
  {
    MapReader range = r.map("range");
    s.range.max_range = range.number("max", s.range.max_range, positive(), "maximum range, m");
    s.range.beams =
        static_cast<int>(range.integer("beams", s.range.beams, 1, 4096, "number of beams"));
    s.range.fov =
        range.number("fov", s.range.fov, config::Range{0.0, 2.0 * std::numbers::pi, true, false},
                     "field of view, rad (a full circle by default)");
    s.range.noise_std =
        range.number("noise_std", s.range.noise_std, non_negative(), "range noise std, m");
    s.range.rate = range.number("rate", s.range.rate, positive(), "scans per second, Hz");
    range.finish();
    const double controls = std::round(1.0 / (s.range.rate * timing.control_dt));
    f.scan_steps = static_cast<std::uint64_t>(std::max(1.0, controls)) * timing.control_steps;
  }
  for (auto [key, value, doc] :
       {std::tuple{"bearing", &s.bearing_noise_std, "landmark bearing noise std, rad"},
        std::tuple{"compass", &s.compass_noise_std, "compass noise std, rad"},
        std::tuple{"odometry", &s.odometry_noise_std,
                   "odometry noise std, relative to u and omega"}}) {
    MapReader m = r.map(key);
    *value = m.number("noise_std", *value, non_negative(), doc);
    m.finish();
  }
  r.finish();
}

// The landmark a family localises with: `landmark: ID`, or the first of the world's.
void read_landmark_choice(MapReader& m, agents::LandmarkLocalisation& l,
                          const environment::WorldSpec& world, bool needed) {
  const auto id = m.text("landmark",
                         "mono-landmark, ekf-bearing: id of the landmark in "
                         "world.landmarks (default: the first)",
                         false);
  if (world.landmarks.empty()) {
    if (needed)
      m.error("method", "'" + config::join_path(m.path(), "method") +
                            "': this method needs a landmark in world.landmarks");
    else if (id)
      m.error("landmark", "'" + config::join_path(m.path(), "landmark") + "': unknown landmark '" +
                              *id + "' (world.landmarks is empty)");
    return;
  }
  std::size_t k = 0;
  if (id) {
    while (k < world.landmarks.size() && world.landmarks[k].id != *id) ++k;
    if (k == world.landmarks.size()) {
      m.error("landmark",
              "'" + config::join_path(m.path(), "landmark") + "': unknown landmark '" + *id + "'");
      return;
    }
  }
  l.landmark = static_cast<std::uint32_t>(k);
  l.position = world.landmarks[k].position.head<2>();
}

void read_mono_landmark(MapReader& m, agents::LandmarkLocalisation& l,
                        const environment::SensorConfig& sensors, const Timing& timing) {
  behaviours::MonoLandmarkParams& p = l.mono;
  p.period = timing.control_dt;
  p.window =
      m.number("window", p.window, positive(), "mono-landmark: window T of the differentiators, s");
  p.kappa =
      static_cast<int>(m.integer("kappa", p.kappa, 0, 8, "mono-landmark: differentiator kappa"));
  p.mu = static_cast<int>(m.integer("mu", p.mu, 0, 8, "mono-landmark: differentiator mu"));
  p.quadrature = m.choice("quadrature", "trapezoidal", {"trapezoidal", "simpson"},
                          "mono-landmark: the differentiators' integration rule") == "simpson"
                     ? behaviours::Quadrature::simpson
                     : behaviours::Quadrature::trapezoidal;
  p.min_lateral_speed = m.number("min_lateral_speed", p.min_lateral_speed, positive(),
                                 "mono-landmark: singular below this |u sin(alpha)|, m/s");
  p.min_rate = m.number("min_rate", p.min_rate, positive(),
                        "mono-landmark: singular below this |alpha' + omega|, rad/s");
  p.model_rate_std = m.number("model_rate_std", 0.001, non_negative(),
                              "mono-landmark: floor under each fix's alpha' error, rad/s");
  p.model_rate_relative =
      m.number("model_rate_relative", 0.05, non_negative(),
               "mono-landmark: ... and its share of the turn rate omega while turning");
  l.settle_std = m.number("settle_std", l.settle_std, positive(),
                          "mono-landmark: the robot seeks fixes until its position std is this, m");
  l.seek.speed = m.number("seek_speed", l.seek.speed, positive(),
                          "mono-landmark: speed while seeking fixes, m/s");
  // The robot knows its sensors' specifications: the fixes are weighed by them.
  p.bearing_noise_std = sensors.bearing_noise_std;
  p.odometry_noise_std = sensors.odometry_noise_std;
  // The discrete weights need a window of at least two periods (an even number for Simpson).
  const double intervals = std::round(p.window / p.period);
  if (intervals < 2.0 ||
      (p.quadrature == behaviours::Quadrature::simpson && std::fmod(intervals, 2.0) != 0.0))
    m.error("window", "'" + config::join_path(m.path(), "window") +
                          "': the window must span at least two control periods (an even number "
                          "of them with simpson)");
}

void read_ekf_bearing(MapReader& m, agents::LandmarkLocalisation& l,
                      const environment::SensorConfig& sensors, const Timing& timing) {
  behaviours::EkfBearingParams& e = l.ekf;
  e.period = timing.control_dt;
  // The filter's noise model is the sensors' specification.
  e.bearing_noise_std = sensors.bearing_noise_std;
  e.compass_noise_std = sensors.compass_noise_std;
  e.odometry_noise_std = sensors.odometry_noise_std;
  e.gate = m.number("gate", e.gate, non_negative(),
                    "ekf-bearing: reject bearings whose squared normalised innovation is above "
                    "this (chi-square, 1 dof); 0: none");
}

void read_localisation(MapReader m, agents::RobotConfig& c,
                       const environment::SensorConfig& sensors,
                       const environment::WorldSpec& world, const Timing& timing) {
  const std::string method = m.choice(
      "method", "ground-truth", {"ground-truth", "odometry", "mono-landmark", "ekf-bearing"},
      "how the robot knows its pose (odometry: dead reckoning from the true start; "
      "mono-landmark: one landmark's bearing, the compass and odometry; ekf-bearing: an EKF "
      "with the same sensors, from the true start; docs/localisation.md)");
  c.localisation = method == "odometry"        ? agents::LocalisationMethod::odometry
                   : method == "mono-landmark" ? agents::LocalisationMethod::mono_landmark
                   : method == "ekf-bearing"   ? agents::LocalisationMethod::ekf_bearing
                                               : agents::LocalisationMethod::ground_truth;
  // Every method's settings are read whatever the method, so that one scenario can be run
  // (or swept) with each method by changing `method` alone; each applies only to its own.
  const bool needs_landmark = c.localisation == agents::LocalisationMethod::mono_landmark ||
                              c.localisation == agents::LocalisationMethod::ekf_bearing;
  read_landmark_choice(m, c.landmark, world, needs_landmark);
  read_mono_landmark(m, c.landmark, sensors, timing);
  read_ekf_bearing(m, c.landmark, sensors, timing);
  m.finish();
}

// A ROS graph resource name, as rosbridge passes it on: letters, digits, '_' and '/'
// separators, no empty part (ROS 2 design "Topic and Service name mapping"). `absolute_ok`:
// a leading '/' is allowed.
bool valid_ros_name(std::string_view name, bool absolute_ok) {
  if (name.empty()) return false;
  if (name.front() == '/') {
    if (!absolute_ok) return false;
    name.remove_prefix(1);
  }
  if (name.empty() || name.back() == '/' || std::isdigit(static_cast<unsigned char>(name.front())))
    return false;
  char previous = '/';
  for (const char ch : name) {
    const bool ok = std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '/';
    if (!ok || (ch == '/' && previous == '/')) return false;
    previous = ch;
  }
  return true;
}

// The `connector:` section (docs/connector.md), over `base` (the family's, for a robot's own).
environment::connectors::ConnectorConfig read_connector(MapReader r,
                                                        environment::connectors::ConnectorConfig c) {
  namespace cn = environment::connectors;
  const auto name = [&](MapReader& m, std::string_view key, const std::string& def,
                        std::string_view doc, bool absolute_ok) {
    std::string v = m.text_or(key, def, doc);
    // Only what this mapping gives: a robot's section inherits its family's, checked there.
    if (m.source(key) != SettingSource::default_value && !v.empty() && !valid_ros_name(v, absolute_ok))
      m.error(key, "'" + config::join_path(m.path(), key) + "': '" + v +
                       "' is not a ROS name (letters, digits, '_', '/' between parts)");
    return v;
  };
  c.ns = name(r, "namespace", c.ns, "the robot's ROS namespace: topics /<namespace>/<name>; "
              "default: the robot's id", false);
  c.ros = r.choice("ros", c.ros == cn::RosVersion::ros1 ? "ros1" : "ros2", {"ros1", "ros2"},
                   "ROS version behind the rosbridge server (header stamps, type names)") == "ros1"
              ? cn::RosVersion::ros1
              : cn::RosVersion::ros2;
  c.twist_stamped = r.boolean("twist_stamped", c.twist_stamped,
                              "command with geometry_msgs/TwistStamped (ROS 2 Jazzy's "
                              "diff_drive_controller) rather than Twist");
  {
    MapReader m = r.map("topics");
    c.cmd_vel = name(m, "cmd_vel", c.cmd_vel, "velocity command (published)", true);
    c.odom = name(m, "odom", c.odom, "nav_msgs/Odometry (subscribed)", true);
    c.scan = name(m, "scan", c.scan, "sensor_msgs/LaserScan (subscribed)", true);
    c.compass = name(m, "compass", c.compass, "std_msgs/Float64 heading, rad (subscribed)", true);
    c.bearing = name(m, "bearing", c.bearing,
                     "std_msgs/Float64 landmark bearings, rad, one topic <bearing>/<landmark id> "
                     "(subscribed)",
                     true);
    c.swarm = name(m, "swarm", c.swarm, "std_msgs/String swarm messages, shared by the fleet", true);
    for (const std::string_view key : {"cmd_vel", "odom", "scan", "compass", "bearing", "swarm"})
      if (m.source(key) != SettingSource::default_value && m.raw(key).present() &&
          m.raw(key).yaml.IsScalar() && m.raw(key).yaml.Scalar().empty())
        m.error(key, "'" + config::join_path(m.path(), key) + "': a topic name cannot be empty");
    m.finish();
  }
  c.timeout = r.number("timeout", c.timeout, config::Range{0.01, 60.0, false, false},
                       "watchdog: no odometry for this long (s) and the robot is stopped");
  c.max_frame_bytes = static_cast<std::size_t>(
      r.integer("max_frame_bytes", static_cast<long long>(c.max_frame_bytes), 1024,
                static_cast<long long>(cn::kMaxFrameBytes),
                "a larger frame from the peer closes the connection, bytes"));
  c.max_queue = static_cast<std::size_t>(
      r.integer("max_queue", static_cast<long long>(c.max_queue), 1, 1000000,
                "frames queued per direction; when full the oldest is dropped"));
  {
    MapReader m = r.map("backoff");
    c.backoff_initial = m.number("initial", c.backoff_initial, config::Range{0.001, 60.0, false, false},
                                 "first wait before reconnecting, s");
    c.backoff_max = m.number("max", c.backoff_max, config::Range{0.001, 600.0, false, false},
                             "longest wait between reconnection attempts, s (doubling up to it)");
    const bool given = m.source("initial") != SettingSource::default_value ||
                       m.source("max") != SettingSource::default_value;
    if (given && c.backoff_max < c.backoff_initial)
      m.error("max", "'" + config::join_path(m.path(), "max") + "' is below 'initial'");
    m.finish();
  }
  r.finish();
  return c;
}

FamilySpec read_family(MapReader r, const std::string& name, const Timing& timing,
                       const environment::WorldSpec& world, bool map_known,
                       std::vector<Diagnostic>& warnings) {
  FamilySpec f;
  f.name = name;
  f.where = r.where();
  agents::RobotConfig& c = f.robot;
  f.model = r.choice("model", "unicycle", {"unicycle", std::string(kCarLike)},
                     "kinematic model: unicycle (eq. 1 of the seed) or car-like (kinematic bicycle "
                     "about the rear-axle centre)");
  const bool car = f.model == kCarLike;
  c.radius = r.number("radius", c.radius, positive(), "footprint radius, m");
  behaviours::CarLikeGeometry geometry;
  if (car) {
    geometry.wheelbase = r.number("wheelbase", geometry.wheelbase, positive(),
                                  "car-like: distance L from the rear axle to the front axle, m");
  } else {
    reject_key(r, "wheelbase", kCarOnly);
  }
  {
    MapReader m = r.map("limits");
    c.limits.v_max = m.number("v_max", c.limits.v_max, positive(), "|v| bound, m/s");
    c.limits.w_max = m.number("w_max", c.limits.w_max, positive(), "|omega| bound, rad/s");
    c.limits.a_max = m.number("a_max", c.limits.a_max, positive(), "|dv/dt| bound, m/s^2");
    c.limits.dw_max = m.number("dw_max", c.limits.dw_max, positive(), "|domega/dt| bound, rad/s^2");
    if (car) {
      geometry.steer_max = m.number(
          "steer_max", geometry.steer_max, config::Range{0.0, std::numbers::pi / 2, true, true},
          "car-like: |steering angle| bound, rad (curvature at most tan(steer_max) / wheelbase)");
    } else {
      reject_key(m, "steer_max", kCarOnly);
    }
    m.finish();
  }
  if (car) {
    c.car_like = geometry;
    // A car has no differential drive: its wheels' settings would mean nothing.
    reject_key(r, "wheels", "a unicycle (a differential drive), not to a car-like family");
  } else {
    MapReader m = r.map("wheels");
    c.wheels.base = m.number("base", c.wheels.base, positive(), "distance between the wheels, m");
    c.wheels.radius = m.number("radius", c.wheels.radius, positive(), "wheel radius, m");
    // Without a given top speed the wheels can do what the limits say: v_max straight on and
    // w_max on the spot (at least the 12 rad/s of earlier versions). Before 0.10.0 it was 12
    // whatever the limits: 0.6 m/s with the default wheels, whatever v_max said.
    const double needed = std::max(c.limits.v_max, 0.5 * c.limits.w_max * c.wheels.base) / c.wheels.radius;
    const bool speed_given = m.source("max_speed") != SettingSource::default_value;
    c.wheels.max_speed = m.number("max_speed", std::max(c.wheels.max_speed, needed), positive(),
                                  "wheel speed limit, rad/s (default: what limits.v_max and w_max "
                                  "need, at least 12)");
    if (speed_given) {
      const double reach = c.wheels.max_speed * c.wheels.radius;
      if (c.limits.v_max > reach * (1.0 + 1e-9))
        warnings.push_back({m.where("max_speed"),
                            "the wheels reach " + config::format_number(reach) + " m/s, below limits.v_max (" +
                                config::format_number(c.limits.v_max) + " m/s): the robot will not go that fast"});
      if (0.5 * c.limits.w_max * c.wheels.base > reach * (1.0 + 1e-9))
        warnings.push_back({m.where("max_speed"),
                            "the wheels turn the robot on the spot at " +
                                config::format_number(2.0 * reach / c.wheels.base) + " rad/s at most, below limits.w_max (" +
                                config::format_number(c.limits.w_max) + " rad/s)"});
    }
    c.wheel_loop.motor_time_constant =
        m.number("motor_time_constant", c.wheel_loop.motor_time_constant, positive(),
                 "first-order time constant of each wheel's motor, s (docs/tracking.md)");
    c.wheel_loop.loop_time_constant =
        m.number("loop_time_constant", c.wheel_loop.loop_time_constant, positive(),
                 "time constant the wheel-speed PI loop is tuned for, s");
    c.wheel_loop.input_limit_factor = m.number(
        "input_limit", c.wheel_loop.input_limit_factor, config::Range{1.0, 100.0, false, false},
        "bound on each motor's input, as a multiple of max_speed");
    m.finish();
  }
  read_sensors(r.map("sensors"), f, timing);
  c.perception.map_known = map_known;
  c.perception.scan.noise_std = f.sensors.range.noise_std;
  read_localisation(r.map("localisation"), c, f.sensors, world, timing);
  {
    MapReader m = r.map("planner");
    const std::string method =
        m.choice("method", "flatness-bspline", {"flatness-bspline", "reactive"},
                 "path planner (docs/planning.md; reactive: docs/baselines.md)");
    c.planner =
        method == "reactive" ? agents::PlannerMethod::reactive : agents::PlannerMethod::flatness;
    if (car && c.planner == agents::PlannerMethod::reactive)
      m.error("method", "'" + config::join_path(m.path(), "method") +
                            "': a car-like family plans with flatness-bspline (the reactive "
                            "baseline's reference turns in place, which a car cannot follow)");
    {
      behaviours::FlatnessPlannerParams& q = c.flatness;
      const auto cp =
          m.integer("control_points", q.control_points, 4, behaviours::kMaxControlPoints,
                    "flatness: B-spline control points per axis");
      const auto deg = m.integer("degree", q.degree, 2, behaviours::kMaxSplineDegree,
                                 "flatness: B-spline degree");
      if (deg >= cp) m.error("degree", "the degree must be below the number of control points");
      q.control_points = static_cast<int>(cp);
      q.degree = static_cast<int>(std::min(deg, cp - 1));
      q.samples = static_cast<int>(
          m.integer("samples", q.samples, 2, 500, "flatness: constraint samples over the horizon"));
      const std::string cost = m.choice("cost", "time", {"time", "energy", "mixed"},
                                        "flatness: the cost, before the strategy changes it");
      c.cost = cost == "energy"  ? behaviours::PlannerCost::energy
               : cost == "mixed" ? behaviours::PlannerCost::mixed
                                 : behaviours::PlannerCost::time;
      q.mix = m.number("mix", q.mix, config::between(0.0, 1.0),
                       "flatness: share of the energy term in the mixed cost");
      c.envelope = m.number("envelope", c.envelope, non_negative(),
                            "flatness: radius kept clear of obstacles and robots, m (a formation "
                            "leader's whole formation; 0: the robot's radius)");
      q.energy_turn_weight = m.number("energy_turn_weight", q.energy_turn_weight, non_negative(),
                                      "flatness: c in the integral of v^2 + c w^2");
      q.safety_margin = m.number("safety_margin", q.safety_margin, non_negative(),
                                 "flatness: added to clearances, m");
      q.max_deviation = m.number("max_deviation", q.max_deviation, positive(),
                                 "flatness: planned section from the intuitive one, at most, m");
      q.neighbour_margin = m.number("neighbour_margin", q.neighbour_margin, non_negative(),
                                    "flatness: added to separations, taken off the radio range, m");
      q.lookahead =
          m.number("lookahead", q.lookahead, positive(),
                   "flatness: the time cost aims this many T_p v_max along the way to the goal");
      q.aim_around_obstacles =
          m.choice("aim", "around-obstacles", {"around-obstacles", "goal-line"},
                   "flatness: the way the time cost aims along (goal-line: the seed's)") ==
          "around-obstacles";
      q.turn_in_place = m.number(
          "turn_in_place", q.turn_in_place, config::between(0.0, 3.2),
          "flatness: at rest, turn in place first when the way is this far off the heading, rad");
      q.keep_right = m.number(
          "keep_right", q.keep_right, config::between(0.0, 1.5),
          "flatness: in a conflict, the aim turned this far clockwise, rad (0: the seed's)");
      q.final_distance =
          m.number("final_distance", q.final_distance, positive(),
                   "flatness: d_ls, the final approach starts within d_ls + T_c v_max, m");
      q.smoothness = m.number("smoothness", q.smoothness, non_negative(),
                              "flatness: weight of the integral of |z''|^2");
      q.max_evaluations =
          static_cast<int>(m.integer("max_evaluations", q.max_evaluations, 5, 100000,
                                     "flatness: cap on the evaluations of one solver run"));
      q.evaluation_budget =
          static_cast<int>(m.integer("evaluation_budget", q.evaluation_budget, 5, 1000000,
                                     "flatness: cap on the evaluations of one plan, all starts"));
      if (q.evaluation_budget < q.max_evaluations)
        m.error("evaluation_budget", "the evaluation budget (" +
                                         std::to_string(q.evaluation_budget) +
                                         ") must be at least max_evaluations (" +
                                         std::to_string(q.max_evaluations) + ")");
      q.max_solve_time = m.number(
          "max_solve_time", q.max_solve_time, non_negative(),
          "flatness: cap on a solve's wall time, s (0: none; makes results machine-dependent)");
      q.tolerance =
          m.number("tolerance", q.tolerance, positive(), "flatness: on the normalised constraints");
      c.keep_connected = m.boolean("keep_connected", c.keep_connected,
                                   "flatness: keep conflicting neighbours within radio range");
    }
    behaviours::ReactiveParams& p = c.reactive;
    p.influence = m.number("influence", p.influence, positive(),
                           "reactive: clearance below which things repel, m");
    p.k_obstacle = m.number("k_obstacle", p.k_obstacle, non_negative(),
                            "reactive: obstacle repulsion at contact");
    p.k_robot =
        m.number("k_robot", p.k_robot, non_negative(), "reactive: neighbour repulsion at contact");
    p.tangential = m.number("tangential", p.tangential, non_negative(),
                            "reactive: sideways share of repulsion");
    p.max_repulsion =
        m.number("max_repulsion", p.max_repulsion, positive(), "reactive: cap on summed repulsion");
    p.heading_gain =
        m.number("heading_gain", p.heading_gain, positive(), "reactive: reference turn gain, 1/s");
    p.leash =
        m.number("leash", p.leash, positive(), "reactive: reference waits beyond this lag, m");
    p.pursuit_gain = m.number("pursuit_gain", p.pursuit_gain, positive(),
                              "reactive: a follower's pull toward its slot, 1/s");
    p.reverse_speed =
        m.number("reverse_speed", p.reverse_speed, non_negative(),
                 "reactive: slower wishes to go backwards are driven in reverse, m/s");
    c.energy_speed = m.number("energy_speed", c.energy_speed, config::Range{0.0, 1.0, true, false},
                              "with the energy cost, the share of v_max the reference cruises at");
    c.energy_acceleration =
        m.number("energy_acceleration", c.energy_acceleration, config::Range{0.0, 1.0, true, false},
                 "with the energy cost, the share of a_max the reference accelerates with");
    m.finish();
  }
  {
    MapReader m = r.map("tracker");
    const std::string method = m.choice("method", "sliding-mode", {"sliding-mode", "kanayama"},
                                        "trajectory tracker (docs/tracking.md)");
    c.tracker = method == "kanayama" ? agents::TrackerMethod::kanayama
                                     : agents::TrackerMethod::sliding_mode;

    c.kanayama.kx =
        m.number("kx", c.kanayama.kx, non_negative(), "kanayama: along-track gain, 1/s");
    c.kanayama.ky =
        m.number("ky", c.kanayama.ky, non_negative(), "kanayama: cross-track gain, 1/m^2");
    c.kanayama.ktheta =
        m.number("ktheta", c.kanayama.ktheta, non_negative(), "kanayama: heading gain, 1/m");
    behaviours::SlidingModeGains& g = c.sliding_mode;
    g.switching_v = m.number("switching_v", g.switching_v, non_negative(),
                             "sliding-mode: switching gain M_v, above the speed disturbance, m/s");
    g.switching_w =
        m.number("switching_w", g.switching_w, non_negative(),
                 "sliding-mode: switching gain M_w, above the turn-rate disturbance, rad/s");
    g.layer_v = m.number("layer_v", g.layer_v, positive(), "sliding-mode: boundary layer phi_v, m");
    g.layer_w =
        m.number("layer_w", g.layer_w, positive(), "sliding-mode: boundary layer phi_w, rad");
    m.finish();
  }
  {
    MapReader m = r.map("safety");
    agents::SafetyConfig& sf = c.safety;
    sf.method = m.choice("method", "barrier", {"barrier", "none"},
                         "the safety layer under the tracker: barrier (control barrier functions, "
                         "docs/safety.md) or none (to measure against)") == "none"
                    ? agents::SafetyMethod::none
                    : agents::SafetyMethod::barrier;
    behaviours::BarrierParams& b = sf.barrier;
    b.gain = m.number("gain", b.gain, positive(),
                      "barrier: gamma, how fast the distance to spare may shrink near it, 1/s");
    b.margin = m.number("margin", b.margin, non_negative(), "barrier: added to every safe distance, m");
    b.lookahead = m.number("lookahead", b.lookahead, config::Range{0.001, 1.0, false, false},
                           "barrier: the controlled point this far ahead of the centre, m");
    b.braking = m.number("braking", b.braking, config::Range{0.0, 1.0, true, false},
                         "barrier: the share of a_max the braking branch assumes");
    b.latency = m.number("latency", b.latency, config::Range{0.0, 10.0, false, false},
                         "barrier: the command acts this late (control period, wheel loop), s");
    sf.memory = m.number("memory", sf.memory, non_negative(),
                         "barrier: a neighbour gone silent stays a growing disc this long, s");
    m.finish();
  }
  {
    MapReader m = r.map("communication");
    c.broadcast_period =
        m.number("period", c.broadcast_period, positive(), "state broadcast period, s");
    c.neighbour_timeout = m.number("timeout", c.neighbour_timeout, positive(),
                                   "a neighbour unheard for longer is forgotten (comm_break), s");
    m.finish();
  }
  {
    MapReader m = r.map("energy");
    f.energy.mass = m.number("mass", f.energy.mass, positive(), "mass, kg");
    f.energy.inertia =
        m.number("inertia", f.energy.inertia, non_negative(), "moment of inertia, kg m^2");
    f.energy.rolling_resistance = m.number("rolling_resistance", f.energy.rolling_resistance,
                                           non_negative(), "rolling resistance coefficient");
    m.finish();
    f.energy.wheel_base = c.wheels.base;
  }
  c.goal_tolerance = r.number("goal_tolerance", c.goal_tolerance, positive(),
                              "a goal is reached within this distance, m");
  c.energy = f.energy;
  {
    MapReader m = r.map("battery");
    behaviours::BatteryModel& b = c.battery;
    b.capacity_j = m.number("capacity", b.capacity_j, positive(), "full charge, J");
    b.initial = m.number("initial", b.initial, config::between(0.0, 1.0),
                         "charge at the start, share of capacity");
    b.idle_w =
        m.number("idle_power", b.idle_w, non_negative(), "constant draw of the electronics, W");
    b.low = m.number("low", b.low, config::between(0.0, 1.0),
                     "below this share of capacity the battery is low");
    m.finish();
  }
  {
    MapReader m = r.map("strategy");
    interactions::StrategyParams& s = f.strategy;
    s.thresholds.satisfaction = m.number("threshold_s", s.thresholds.satisfaction, non_negative(),
                                         "Threshold_S of the cooperation table");
    s.thresholds.fulfilment = m.number("threshold_a", s.thresholds.fulfilment, non_negative(),
                                       "Threshold_A of the cooperation table");
    s.satisfaction.congestion_radius =
        m.number("congestion_radius", s.satisfaction.congestion_radius, positive(),
                 "radius of the free space f_S measures, m");
    s.cooperation_timeout = m.number("cooperation_timeout", s.cooperation_timeout, positive(),
                                     "an intermediate objective is given up after this, s");
    s.waypoint_tolerance = m.number("waypoint_tolerance", s.waypoint_tolerance, positive(),
                                    "an intermediate objective is reached within this, m");
    s.stall_window = m.number("stall_window", s.stall_window, positive(),
                              "stalled: no nearer to the goal by stall_speed v_max stall_window "
                              "within this long, s");
    s.stall_speed = m.number("stall_speed", s.stall_speed, config::between(0.0, 1.0),
                             "stalled: below this share of v_max on average toward the goal");
    m.finish();
  }
  f.connector = read_connector(r.map("connector"), {});
  r.finish();
  return f;
}

// ---- agents --------------------------------------------------------------------------------

// The position's place along a Z-order (Morton) curve over the area, 16 bits per axis.
std::uint32_t z_order(const Vector2d& p, const environment::Box& area) {
  const auto quantise = [](double v, double lo, double hi) {
    const double u = std::clamp((v - lo) / (hi - lo), 0.0, 1.0);
    return static_cast<std::uint32_t>(u * 65535.0);
  };
  const auto spread = [](std::uint32_t v) {  // bit k of v goes to bit 2k
    v = (v | (v << 8)) & 0x00FF00FFu;
    v = (v | (v << 4)) & 0x0F0F0F0Fu;
    v = (v | (v << 2)) & 0x33333333u;
    v = (v | (v << 1)) & 0x55555555u;
    return v;
  };
  return spread(quantise(p.x(), area.min.x(), area.max.x())) |
         (spread(quantise(p.y(), area.min.y(), area.max.y())) << 1);
}

struct PendingLeader {
  std::size_t follower;
  std::string leader;
  SourceLocation where;
};

std::optional<std::size_t> family_index(MapReader& r, const std::vector<FamilySpec>& families) {
  auto name = r.text("family", "family of this robot", true);
  if (!name) return std::nullopt;
  for (std::size_t i = 0; i < families.size(); ++i)
    if (families[i].name == *name) return i;
  std::set<std::string, std::less<>> known;
  for (const FamilySpec& f : families) known.insert(f.name);
  std::string msg = "unknown family '" + *name + "'";
  const std::string near = config::suggestion(*name, known);
  if (!near.empty()) msg += " (did you mean '" + near + "'?)";
  r.error("family", msg);
  return std::nullopt;
}

void read_single_agent(MapReader r, const std::vector<FamilySpec>& families,
                       std::vector<AgentSpec>& agents, std::vector<PendingLeader>& leaders) {
  AgentSpec a;
  a.where = r.where();
  auto id = r.text("id", "unique robot name", true);
  auto family = family_index(r, families);
  auto pose = r.numbers("pose", {2, 3}, config::any(), "[x, y] or [x, y, theta], m and rad", true);
  const auto goal =
      r.numbers("goal", {2, 3}, config::any(),
                "goal [x, y], or [x, y, theta] to arrive facing theta, m and rad", false);
  if (goal) {
    a.goal = Vector2d((*goal)[0], (*goal)[1]);
    if (goal->size() == 3) a.goal_heading = behaviours::wrap_angle((*goal)[2]);
  }
  auto leader =
      r.text("leader", "id of the robot this one follows, or `nearest` (the closest robot)", false);
  const bool has_offset = r.present("offset");
  a.offset = r.point("offset", Vector2d(0, 0), "formation slot in the leader's frame [x, y], m");
  // Its own connector settings, over its family's (a real robot's namespace, say).
  if (r.present("connector"))
    a.connector = read_connector(r.map("connector"), family ? families[*family].connector
                                                            : environment::connectors::ConnectorConfig{});
  r.finish();
  if (leader && a.goal) r.error("goal", "a follower (with 'leader') has no goal of its own");
  if (leader && family && families[*family].model == kCarLike)
    r.error("leader",
            "a car-like robot cannot be a follower in this version (followers pursue "
            "their slot with the reactive planner, whose reference turns in place)");
  if (has_offset && !leader)
    r.error("offset", "'offset' applies only to a follower (with 'leader')");
  if (id && *id == kNearest) r.error("id", "'nearest' is reserved (for `leader: nearest`)");
  if (!id || !family || !pose) return;
  a.id = *id;
  a.family = *family;
  a.pose = {(*pose)[0], (*pose)[1], pose->size() == 3 ? behaviours::wrap_angle((*pose)[2]) : 0.0};
  a.pose_where = r.where("pose");
  a.goal_where = r.where("goal");
  if (leader && *leader == kNearest) {
    a.follow_nearest = true;
  } else if (leader) {
    leaders.push_back({agents.size(), *leader, r.where("leader")});
  }
  agents.push_back(std::move(a));
}

void read_group(MapReader r, const Scenario& sc, std::vector<AgentSpec>& agents) {
  auto name = r.text("group", "group name; robots are named <group>1, <group>2, ...", true);
  auto family = family_index(r, sc.families);
  auto count = r.integer("count", 1, kMaxRobots, "number of robots", true);
  const std::string layout =
      r.choice("layout", "circle", {"circle", "grid", "random"}, "how the robots are placed");
  const std::string goals =
      r.choice("goals", "none", {"none", "antipodal", "random"}, "where the robots go");
  const bool has_offset = r.present("goal_offset");
  const Vector2d goal_offset =
      r.point("goal_offset", Vector2d(0, 0), "every goal is the start shifted by this [dx, dy], m");
  Vector2d center(0, 0);
  double radius = 0.0, spacing = 1.0, heading = 0.0;
  long long columns = 0;
  environment::Box area = sc.world.bounds;
  if (layout == "circle") {
    center = r.point("center", Vector2d(0, 0), "circle layout: centre [x, y], m");
    radius = r.number("radius", positive(), "circle layout: radius, m", true).value_or(0.0);
  } else if (layout == "grid") {
    center =
        r.point("origin", Vector2d(0, 0), "grid layout: position of the first robot [x, y], m");
    spacing = r.number("spacing", 1.0, positive(), "grid layout: distance between neighbours, m");
    columns = r.integer("columns", 0, 0, kMaxRobots, "grid layout: robots per row (0: a square)");
    heading = r.number("heading", 0.0, config::any(), "grid layout: initial heading, rad");
  } else {
    MapReader a = r.map("area");
    area.min = a.point("min", sc.world.bounds.min, "random layout: lower-left corner [x, y], m");
    area.max = a.point("max", sc.world.bounds.max, "random layout: upper-right corner [x, y], m");
    a.finish();
    if (!(area.max.x() > area.min.x() && area.max.y() > area.min.y()))
      r.error("area", "the area's max must lie above and right of its min");
  }
  r.finish();
  if (has_offset && goals != "none")
    r.error("goal_offset", "give either 'goals' or 'goal_offset', not both");
  if (!name || !family || !count || radius < 0.0) return;
  const auto n = static_cast<std::size_t>(*count);
  const double robot_radius = sc.families[*family].robot.radius;

  environment::Rng rng = environment::Rng::stream(sc.seed, environment::hash_name(*name),
                                                  environment::Purpose::layout);
  const environment::ObstacleMap map(sc.world.bounds, sc.world.obstacles);
  // Random placement: rejection sampling against obstacles and the points placed so far, which
  // are hashed into cells of that size, so that placing N robots costs O(N).
  const double gap = 3.0 * robot_radius;
  struct Placed {
    std::vector<Vector2d> points;
    std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells;
  };
  const auto cell_key = [&](double x, double y) {
    const auto cx = static_cast<std::int64_t>(std::floor(x / gap));
    const auto cy = static_cast<std::int64_t>(std::floor(y / gap));
    return (static_cast<std::uint64_t>(cx) << 32) ^ static_cast<std::uint32_t>(cy);
  };
  const auto clear_of = [&](const Placed& placed, const Vector2d& p) {
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        auto it = placed.cells.find(cell_key(p.x() + dx * gap, p.y() + dy * gap));
        if (it == placed.cells.end()) continue;
        for (std::uint32_t k : it->second)
          if ((placed.points[k] - p).norm() < gap) return false;
      }
    }
    return true;
  };
  const auto sample_free = [&](Placed& placed) -> bool {
    for (int attempt = 0; attempt < 10000; ++attempt) {
      const Vector2d p(rng.uniform(area.min.x(), area.max.x()),
                       rng.uniform(area.min.y(), area.max.y()));
      if (map.nearest(p).distance < robot_radius * 1.5) continue;
      if (!clear_of(placed, p)) continue;
      placed.cells[cell_key(p.x(), p.y())].push_back(
          static_cast<std::uint32_t>(placed.points.size()));
      placed.points.push_back(p);
      return true;
    }
    return false;
  };

  std::vector<Vector2d> starts;

  if (layout == "circle") {
    for (std::size_t k = 0; k < n; ++k) {
      const double phi = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
      starts.push_back(center + radius * Vector2d(std::cos(phi), std::sin(phi)));
    }
  } else if (layout == "grid") {
    const auto cols = columns > 0
                          ? static_cast<std::size_t>(columns)
                          : static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
    for (std::size_t k = 0; k < n; ++k)
      starts.push_back(center + spacing * Vector2d(static_cast<double>(k % cols),
                                                   static_cast<double>(k / cols)));
  } else {
    Placed placed;
    for (std::size_t k = 0; k < n; ++k) {
      if (!sample_free(placed)) {
        r.error_here("cannot place robot " + std::to_string(k + 1) + " of group '" + *name +
                     "' clear of obstacles and other robots in its area");
        return;
      }
    }
    starts = std::move(placed.points);
    // Numbered along a Z-order curve, so that robots near each other have near indices: a big
    // swarm then works on memory that is near too.
    std::stable_sort(starts.begin(), starts.end(), [&](const Vector2d& a, const Vector2d& b) {
      return z_order(a, area) < z_order(b, area);
    });
  }
  Vector2d mid = Vector2d::Zero();
  for (const Vector2d& p : starts) mid += p;
  mid /= static_cast<double>(n);
  if (layout == "circle") mid = center;

  Placed goal_points;
  if (goals == "random") {
    for (std::size_t k = 0; k < n; ++k) {
      if (!sample_free(goal_points)) {
        r.error_here("cannot place goal " + std::to_string(k + 1) + " of group '" + *name +
                     "' clear of obstacles");
        return;
      }
    }
  }
  for (std::size_t k = 0; k < n; ++k) {
    AgentSpec a;
    a.id = *name + std::to_string(k + 1);
    a.family = *family;
    a.group = *name;
    a.where = a.pose_where = a.goal_where = r.where();
    const Vector2d& p = starts[k];
    double theta = heading;
    if (layout == "circle") theta = std::atan2(center.y() - p.y(), center.x() - p.x());
    if (layout == "random") theta = rng.uniform(-std::numbers::pi, std::numbers::pi);
    a.pose = {p.x(), p.y(), behaviours::wrap_angle(theta)};
    if (goals == "antipodal") a.goal = 2.0 * mid - p;
    if (goals == "random") a.goal = goal_points.points[k];
    if (has_offset) a.goal = p + goal_offset;
    agents.push_back(std::move(a));
  }
}

void check_placement(const Scenario& sc, Diagnostics& diag) {
  const environment::ObstacleMap map(sc.world.bounds, sc.world.obstacles);
  std::vector<environment::Vec2> positions;
  double max_radius = 0.0;
  for (const AgentSpec& a : sc.agents) {
    positions.emplace_back(a.pose.x, a.pose.y);
    max_radius = std::max(max_radius, sc.families[a.family].robot.radius);
  }
  // Why a disc of radius r at p does not fit where it is, or empty.
  const auto misfit = [&](const environment::Vec2& p, double r) -> std::string {
    if (!sc.world.bounds.contains(p)) return "outside the world's bounds";
    const auto hit = map.nearest(p);
    if (hit.distance >= r) return "";
    if (hit.index == environment::ObstacleMap::kWalls) return "touching the world's bounds";
    return (hit.distance < 0.0 ? "inside obstacle '" : "touching obstacle '") +
           sc.world.obstacles[static_cast<std::size_t>(hit.index)].id + "'";
  };
  for (std::size_t i = 0; i < sc.agents.size(); ++i) {
    const AgentSpec& a = sc.agents[i];
    const double r = sc.families[a.family].robot.radius;
    if (const std::string why = misfit(positions[i], r); !why.empty())
      diag.error(a.pose_where, "robot '" + a.id + "' starts " + why);
    if (a.goal) {
      if (const std::string why = misfit(*a.goal, r); !why.empty())
        diag.error(a.goal_where, "the goal of robot '" + a.id + "' is " + why +
                                     " (for a robot of radius " + config::format_number(r) + " m)");
    }
  }
  // Overlaps, through the same grid the simulator uses.
  environment::RobotGrid grid(sc.world.bounds, std::max(1.0, 4.0 * max_radius),
                              4 * positions.size() + 1024);
  grid.rebuild(positions);
  std::size_t reported = 0;
  for (std::size_t i = 0; i < positions.size() && reported < 20; ++i) {
    const double ri = sc.families[sc.agents[i].family].robot.radius;
    grid.for_each_near(positions[i], ri + max_radius, [&](std::uint32_t j) {
      if (j <= i) return;
      const double rj = sc.families[sc.agents[j].family].robot.radius;
      if ((positions[j] - positions[i]).norm() < ri + rj && reported++ < 20)
        diag.error(sc.agents[j].where, "robot '" + sc.agents[j].id + "' overlaps robot '" +
                                           sc.agents[i].id + "' at the start");
    });
  }
}

// Each robot's own topics (docs/connector.md) are its own: two robots, or two readings of one,
// on one topic would take each other's commands or measurements. The swarm topic is shared.
void check_connector_topics(const Scenario& sc, Diagnostics& diag) {
  namespace cn = environment::connectors;
  std::map<std::string, std::size_t> owner;
  for (std::size_t i = 0; i < sc.agents.size(); ++i) {
    const cn::RobotTopics t = connector_topics(sc, i);
    std::vector<std::pair<std::string, std::string>> topics{
        {"cmd_vel", t.cmd_vel}, {"odom", t.odom}, {"scan", t.scan}, {"compass", t.compass}};
    for (const std::string& b : t.bearings) topics.emplace_back("bearing", b);
    std::set<std::string> mine;
    for (const auto& [what, topic] : topics) {
      if (topic == t.swarm || !mine.insert(topic).second) {
        diag.error(sc.agents[i].where, "robot '" + sc.agents[i].id + "': its " + what + " topic " +
                                           topic + " is also another of its own topics");
        continue;
      }
      const auto [it, fresh] = owner.emplace(topic, i);
      if (!fresh)
        diag.error(sc.agents[i].where, "robot '" + sc.agents[i].id + "': its " + what + " topic " +
                                           topic + " is also robot '" + sc.agents[it->second].id +
                                           "''s: give each robot its own connector namespace");
    }
  }
}

void resolve_leaders(Scenario& sc, const std::vector<PendingLeader>& pending, Diagnostics& diag) {
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < sc.agents.size(); ++i) index.emplace(sc.agents[i].id, i);
  for (const PendingLeader& p : pending) {
    auto it = index.find(p.leader);
    if (it == index.end()) {
      diag.error(p.where, "unknown leader '" + p.leader + "'");
    } else if (it->second == p.follower) {
      diag.error(p.where, "robot '" + p.leader + "' cannot follow itself");
    } else {
      sc.agents[p.follower].leader = it->second;
    }
  }
  // No cycles: walking up from any robot must end at a robot without a leader. A walk that
  // comes back to a robot it visited has found a cycle; it is reported once, naming its members.
  std::vector<int> walk(sc.agents.size(), -1);  // the walk that first visited each robot
  for (std::size_t i = 0; i < sc.agents.size(); ++i) {
    std::size_t at = i;
    while (walk[at] < 0) {
      walk[at] = static_cast<int>(i);
      if (!sc.agents[at].leader) break;
      at = *sc.agents[at].leader;
    }
    if (walk[at] != static_cast<int>(i) || !sc.agents[at].leader) continue;
    // `at` is on a cycle found by this walk.
    std::string names = sc.agents[at].id;
    for (std::size_t k = *sc.agents[at].leader; k != at; k = *sc.agents[k].leader)
      names += " -> " + sc.agents[k].id;
    names += " -> " + sc.agents[at].id;
    const auto p = std::find_if(pending.begin(), pending.end(),
                                [&](const PendingLeader& l) { return l.follower == at; });
    diag.error(p != pending.end() ? p->where : sc.agents[at].where, "a cycle of leaders: " + names);
  }
}

}  // namespace

namespace {

// ---- strategy (ioda:) ----------------------------------------------------------------------

// The default files name one family, `Robot`, which stands for every robot family: each cell
// is repeated for every (source, target) pair of families.
void expand_default_families(IodaModel& model, const std::vector<FamilySpec>& families) {
  const std::string robot = engine::Family::key(kDefaultStrategyFamily);
  const auto names = [&](const std::string& name) {
    std::vector<std::string> out;
    if (engine::Family::key(name) != robot) return std::vector<std::string>{name};
    for (const FamilySpec& f : families) out.push_back(f.name);
    return out;
  };
  std::vector<engine::Cell> cells;
  std::vector<IodaSources::CellAt> cells_at;
  for (std::size_t k = 0; k < model.spec.cells.size(); ++k) {
    const engine::Cell& c = model.spec.cells[k];
    for (const std::string& s : names(c.source)) {
      const std::vector<std::string> targets =
          c.target ? names(*c.target) : std::vector<std::string>{""};
      for (const std::string& t : targets) {
        engine::Cell copy = c;
        copy.source = s;
        if (c.target) copy.target = t;
        cells.push_back(std::move(copy));
        cells_at.push_back(model.where.cells[k]);
      }
    }
  }
  model.spec.cells = std::move(cells);
  model.where.cells = std::move(cells_at);
  std::vector<engine::UpdateCell> updates;
  std::vector<IodaSources::CellAt> updates_at;
  for (std::size_t k = 0; k < model.spec.updates.size(); ++k) {
    for (const std::string& s : names(model.spec.updates[k].source)) {
      engine::UpdateCell copy = model.spec.updates[k];
      copy.source = s;
      updates.push_back(std::move(copy));
      updates_at.push_back(model.where.updates[k]);
    }
  }
  model.spec.updates = std::move(updates);
  model.where.updates = std::move(updates_at);
}

// One of `interactions` and `matrix`: a file (NetLogo text or YAML) or an inline YAML list.
void read_ioda_part(MapReader& r, std::string_view key, const std::string& format,
                    const std::string& scenario_file, IodaModel& model,
                    std::vector<std::string>& files) {
  Diagnostics& diag = r.context().diag;
  r.note_raw(key, "file (.interactions, .matrix, .yaml, .txt) or inline list",
             key == "interactions" ? "the interactions of the strategy"
                                   : "its interaction and update matrices",
             true);
  const Node n = r.raw(key);
  const bool interactions = key == "interactions";
  if (!n.present()) {
    r.error_here("'ioda' needs both 'interactions' and 'matrix'");
    return;
  }
  if (n.yaml.IsSequence()) {
    if (interactions) {
      read_yaml_interactions(r, key, model);
    } else {
      read_yaml_matrix(r, key, model);
    }
    return;
  }
  if (!n.yaml.IsScalar()) {
    diag.error(n.where(), "'ioda." + std::string(key) + "' is a file name or a list, got " +
                              config::describe(n.yaml));
    return;
  }
  // Relative paths are relative to the file that names them.
  std::filesystem::path path(n.yaml.Scalar());
  if (path.is_relative()) path = std::filesystem::path(scenario_file).parent_path() / path;
  const std::string p = path.lexically_normal().string();
  const std::string ext = path.extension().string();
  std::string kind = format;
  if (kind == "auto") {
    if (ext == ".interactions" || ext == ".matrix") kind = "netlogo";
    if (ext == ".yaml" || ext == ".yml") kind = "yaml";
  }
  if (kind == "auto") {
    diag.error(
        n.where(),
        "cannot tell the format of '" + n.yaml.Scalar() +
            "': name it .interactions, .matrix or .yaml, or say `format: netlogo` (or yaml)");
    return;
  }
  if (!std::filesystem::exists(path)) {
    diag.error(n.where(), "no such file: '" + p + "'");
    return;
  }
  files.push_back(p);
  if (kind == "netlogo") {
    const std::string text = read_file_text(p, diag);
    if (interactions) {
      read_netlogo_interactions(text, p, model, diag);
    } else {
      read_netlogo_matrix(text, p, model, diag);
    }
    return;
  }
  // A YAML file with `interactions:` and/or `matrix:`; only the part asked for is read here.
  const Node root = config::load_file(p, diag);
  if (!root.present()) return;
  config::Context ctx{diag, nullptr, nullptr, {}};
  MapReader fr(ctx, root, "", "");
  if (interactions) {
    read_yaml_interactions(fr, "interactions", model);
  } else {
    read_yaml_matrix(fr, "matrix", model);
  }
  fr.raw("interactions");
  fr.raw("matrix");
  fr.finish();
}

void read_ioda(MapReader r, Scenario& sc, Diagnostics& diag, std::vector<Diagnostic>& warnings) {
  IodaModel model;
  const std::size_t errors_before = diag.size();
  if (!r.present("interactions") && !r.present("matrix")) {
    r.raw("interactions");
    r.raw("matrix");
    r.raw("format");
    r.finish();
    const ShippedFile in = default_interactions(), mx = default_matrix();
    read_netlogo_interactions(in.text, in.path, model, diag);
    read_netlogo_matrix(mx.text, mx.path, model, diag);
    expand_default_families(model, sc.families);
    sc.strategy_files = {in.path, mx.path};
  } else {
    const std::string format =
        r.choice("format", "auto", {"auto", "netlogo", "yaml"},
                 "format of the files (auto: by extension; needed for .txt)");
    read_ioda_part(r, "interactions", format, sc.file, model, sc.strategy_files);
    read_ioda_part(r, "matrix", format, sc.file, model, sc.strategy_files);
    r.finish();
  }
  warnings.insert(warnings.end(), model.warnings.begin(), model.warnings.end());
  if (diag.size() != errors_before || sc.families.empty()) return;
  std::vector<engine::Family> families;
  for (const FamilySpec& f : sc.families) families.push_back(interactions::robot_family(f.name));
  sc.strategy = compile_model(model, std::move(families), diag);
}

Scenario load_root(const std::string& file, const Node& root, config::Overrides& overrides,
                   Diagnostics& diag, const LoadOptions& options) {
  config::Context ctx{diag, &overrides, options.log, {}};
  if (!root.yaml.IsMap())
    throw InputError(root.where(), "a scenario is a YAML mapping that starts with 'robocoop: 1'");

  Scenario sc;
  sc.file = file;
  MapReader r(ctx, root, "", "");
  if (auto v = r.integer("robocoop", 0, 1000000, "scenario format version", true); v && *v != 1)
    r.error("robocoop", "unsupported scenario format version " + std::to_string(*v) +
                            " (this robocoop reads 1)");
  sc.name = r.text("name", "scenario name", true).value_or("");
  sc.seed = static_cast<std::uint64_t>(
      r.integer("seed", 1, 0, std::numeric_limits<long long>::max(), "scenario seed"));
  if (options.seed) sc.seed = *options.seed;
  sc.duration = r.number("duration", sc.duration, config::Range{0.0, 1e7, true, false},
                         "simulated seconds, upper bound");
  sc.stop_when =
      r.choice("stop_when", "all_goals_reached", {"all_goals_reached", "duration"},
               "end the run when every robot with a goal reached it, or at duration") == "duration"
          ? StopWhen::duration
          : StopWhen::all_goals_reached;
  sc.timing = read_timing(r.map("timing"));
  sc.world = read_world(r.map("world"), sc.map_known);
  sc.radio = read_radio(r.map("radio"));

  {
    const Node families = r.raw("families");
    if (!families.present()) {
      r.error_here("missing 'families' (the robot families of this scenario)");
    } else if (!families.yaml.IsMap() || families.yaml.size() == 0) {
      diag.error(families.where(),
                 "'families' must be a mapping of family names to their settings");
    } else {
      MapReader fr(ctx, families, "families", "families");
      for (auto it = families.yaml.begin(); it != families.yaml.end(); ++it) {
        const std::string name = it->first.Scalar();
        sc.families.push_back(
            read_family(fr.map(name, "<family>"), name, sc.timing, sc.world, sc.map_known, sc.warnings));
      }
    }
  }
  // What every robot knows of its world: the radio's range and the walls of the bounds.
  for (FamilySpec& f : sc.families) {
    f.robot.comm_range = sc.radio.range;
    f.robot.bounds = std::make_pair(sc.world.bounds.min, sc.world.bounds.max);
  }

  std::vector<PendingLeader> leaders;
  {
    const auto items = config::list_items(r, "agents", true);
    if (const Node a = r.raw("agents"); a.present() && a.yaml.IsSequence() && a.yaml.size() == 0)
      r.error("agents", "'agents' must list at least one robot");

    for (std::size_t i = 0; i < items.size(); ++i) {
      const std::string name = config::item_name(items[i], i);
      const bool group = items[i].yaml.IsMap() && items[i].yaml["group"].IsDefined();
      MapReader ar(ctx, items[i], "agents." + name, group ? "agents.<group>" : "agents.<id>");
      if (group) {
        read_group(std::move(ar), sc, sc.agents);
      } else {
        read_single_agent(std::move(ar), sc.families, sc.agents, leaders);
      }
    }
  }
  {
    std::map<std::string, const AgentSpec*> seen;
    for (const AgentSpec& a : sc.agents) {
      auto [it, fresh] = seen.emplace(a.id, &a);
      if (!fresh) diag.error(a.where, "duplicate robot id '" + a.id + "'");
    }
  }

  read_ioda(r.map("ioda"), sc, diag, sc.warnings);

  const auto disturbances = config::list_items(r, "disturbances", false);

  for (std::size_t i = 0; i < disturbances.size(); ++i) {
    MapReader d(ctx, disturbances[i], "disturbances." + std::to_string(i), "disturbances.<index>");
    const bool fault =
        d.choice("kind", "bias", {"bias", "planner_failure"},
                 "bias: added to what the body does; planner_failure: flatness planner solves fail "
                 "(docs/safety.md)") == "planner_failure";
    const auto agent = d.text("agent",
                              fault ? "id of the robot whose solves fail (default: every robot)"
                                    : "id of the disturbed robot",
                              !fault);
    DisturbanceSpec spec;
    spec.disturbance.from = d.number("from", 0.0, non_negative(), "start, s");
    spec.disturbance.to =
        d.number("to", sc.duration, non_negative(), "end, s (default: the duration)");
    if (fault) {
      reject_key(d, "v_bias", "a bias disturbance (kind: bias)");
      reject_key(d, "w_bias", "a bias disturbance (kind: bias)");
      const auto share = d.number("share", config::Range{0.0, 1.0, true, false},
                                  "planner_failure: the share of solves that fail, in (0, 1]", true);
      spec.planner_fault = agents::PlannerFault{spec.disturbance.from, spec.disturbance.to, share.value_or(0.0)};
    } else {
      reject_key(d, "share", "a planner_failure disturbance (kind: planner_failure)");
      spec.disturbance.v_bias =
          d.number("v_bias", 0.0, config::any(), "added to the realised v, m/s");
      spec.disturbance.w_bias =
          d.number("w_bias", 0.0, config::any(), "added to the realised omega, rad/s");
    }
    d.finish();
    if (spec.disturbance.to <= spec.disturbance.from)
      d.context().diag.error(d.where_given({"to", "from"}),
                             "the disturbance must end ('to', " +
                                 config::format_number(spec.disturbance.to) +
                                 " s) after it starts ('from', " +
                                 config::format_number(spec.disturbance.from) + " s)");

    if (!agent) {
      if (fault) sc.disturbances.push_back(spec);
      continue;
    }
    auto it = std::find_if(sc.agents.begin(), sc.agents.end(),
                           [&](const AgentSpec& a) { return a.id == *agent; });
    if (it == sc.agents.end()) {
      d.error("agent", "unknown robot '" + *agent + "'");
      continue;
    }
    spec.agent = static_cast<std::size_t>(it - sc.agents.begin());
    sc.disturbances.push_back(spec);
  }
  {
    MapReader rec = r.map("record");
    sc.record_every = rec.number("every", sc.record_every, positive(), "pose sample period, s");
    rec.finish();
    MapReader m = r.map("metrics");
    sc.transient = m.number("transient", sc.transient, non_negative(),
                            "error metrics ignore the first seconds of a run, s");
    m.finish();
  }
  r.finish();
  overrides.report_unused(diag, ctx.asked);

  diag.throw_if_any();

  resolve_leaders(sc, leaders, diag);
  check_placement(sc, diag);
  check_connector_topics(sc, diag);
  diag.throw_if_any();

  nlohmann::json params = nlohmann::json::object();
  for (const std::string& a : options.overrides) {
    const auto eq = a.find('=');
    Diagnostics ignore;
    const Node v = config::load_text(a.substr(eq + 1), std::make_shared<config::Origin>(), ignore);
    params[a.substr(0, eq)] = to_json(v.yaml);
  }
  sc.params_json = params.dump();
  return sc;
}

}  // namespace

Scenario load_scenario(const std::string& file, const LoadOptions& options) {
  Diagnostics diag;
  config::Overrides overrides(options.overrides, diag);
  const Node root = config::load_file(file, diag);
  diag.throw_if_any();
  return load_root(file, root, overrides, diag, options);
}

Scenario load_scenario_text(const std::string& text, const std::string& name,
                            const LoadOptions& options) {
  Diagnostics diag;
  config::Overrides overrides(options.overrides, diag);
  const Node root = config::load_text(
      text, std::make_shared<config::Origin>(config::Origin{name, 1, 1, nullptr}), diag);
  diag.throw_if_any();
  return load_root(name, root, overrides, diag, options);
}

}  // namespace robocoop::experiments
