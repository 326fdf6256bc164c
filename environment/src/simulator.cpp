#include "robocoop/environment/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "robocoop/behaviours/models/unicycle.hpp"

namespace robocoop::environment {

using behaviours::Pose2;
using behaviours::Twist;
using behaviours::wrap_angle;

// The simulated body behind a robot's RobotIO.
class Simulator::Body final : public RobotIO {
 public:
  Body(Simulator& sim, std::size_t index, std::uint64_t seed)
      : sim_(sim),
        index_(index),
        odometry_rng_(Rng::stream(seed, index, Purpose::odometry)),
        compass_rng_(Rng::stream(seed, index, Purpose::compass)),
        bearing_rng_(Rng::stream(seed, index, Purpose::bearing)),
        range_rng_(Rng::stream(seed, index, Purpose::range)) {}

  const Measurements& read() override { return m_; }
  void write(const Twist& command) override {
    // A command that is not finite is refused: the body brakes instead of moving on NaN.
    sim_.bodies_[index_].command =
        std::isfinite(command.v) && std::isfinite(command.w) ? command : Twist{};
  }
  void broadcast(const SwarmMessage& message) override {
    outbox_.push_back(message);
    outbox_.back().sender = static_cast<std::uint32_t>(index_);
  }

  void sense(bool with_scan);

  std::vector<SwarmMessage> outbox_;
  std::vector<SwarmMessage> arriving_;

 private:
  void scan();

  Simulator& sim_;
  std::size_t index_;
  Rng odometry_rng_, compass_rng_, bearing_rng_, range_rng_;
  Measurements m_;
  std::vector<int> obstacle_candidates_;
  std::vector<Circle> robot_candidates_;
};

void Simulator::Body::sense(bool with_scan) {
  const BodyState& b = sim_.bodies_[index_];
  const SensorConfig& s = b.spec.sensors;
  const double t = sim_.time();
  m_.time = t;
  m_.odometry = {t, b.wheels.v * (1.0 + s.odometry_noise_std * odometry_rng_.normal()),
                 b.wheels.w * (1.0 + s.odometry_noise_std * odometry_rng_.normal())};
  m_.compass = wrap_angle(b.pose.theta + s.compass_noise_std * compass_rng_.normal());
  const auto& landmarks = sim_.world_.landmarks;
  m_.bearings.resize(landmarks.size());
  for (std::size_t k = 0; k < landmarks.size(); ++k) {
    const double direction =
        std::atan2(landmarks[k].position.y() - b.pose.y, landmarks[k].position.x() - b.pose.x);
    m_.bearings[k] = {
        static_cast<std::uint32_t>(k),
        wrap_angle(direction - b.pose.theta + s.bearing_noise_std * bearing_rng_.normal())};
  }
  m_.scan_is_new = with_scan;
  if (with_scan) scan();
  m_.ground_truth = b.pose;
  m_.inbox.swap(arriving_);
  arriving_.clear();
}

void Simulator::Body::scan() {
  const BodyState& b = sim_.bodies_[index_];
  const RangeSensorConfig& c = b.spec.sensors.range;
  const Vec2 origin(b.pose.x, b.pose.y);
  // The obstacles within range, and the candidates the beams are cast among.
  sim_.obstacles_.shapes_within(origin, c.max_range, obstacle_candidates_, m_.obstacles);
  robot_candidates_.clear();
  sim_.grid_.for_each_near(origin, c.max_range + sim_.max_radius_, [&](std::uint32_t j) {
    if (j == index_) return;
    const double r = sim_.bodies_[j].spec.radius;
    const Vec2& p = sim_.positions_[j];
    if ((p - origin).norm() <= c.max_range + r) robot_candidates_.push_back({p, r});
  });

  const BeamLayout layout = beam_layout(c);
  RangeScan& scan = m_.scan;
  scan.stamp = sim_.time();
  scan.angle_min = layout.angle_min;
  scan.angle_increment = layout.increment;
  scan.range_max = c.max_range;
  scan.ranges.resize(static_cast<std::size_t>(c.beams));
  // Beam directions by turning the first one by the increment, beam after beam: two sines and
  // cosines per scan rather than two per beam.
  const double first = b.pose.theta + layout.angle_min;
  Vec2 dir(std::cos(first), std::sin(first));
  const double ci = std::cos(layout.increment), si = std::sin(layout.increment);
  for (int k = 0; k < c.beams;
       ++k, dir = Vec2(ci * dir.x() - si * dir.y(), si * dir.x() + ci * dir.y())) {
    double range = sim_.obstacles_.ray_cast(origin, dir, c.max_range, obstacle_candidates_);
    for (const Circle& other : robot_candidates_)
      if (auto hit = ray_cast(origin, dir, range, other)) range = std::min(range, *hit);
    if (range < c.max_range)
      range = std::clamp(range + c.noise_std * range_rng_.normal(), 0.0, c.max_range);
    scan.ranges[static_cast<std::size_t>(k)] = range;
  }
}

namespace {

double largest_radius(const std::vector<BodySpec>& bodies) {
  double r = 0.0;
  for (const BodySpec& b : bodies) r = std::max(r, b.radius);
  return r;
}

}  // namespace

Simulator::Simulator(const WorldSpec& world, std::vector<BodySpec> bodies, const RadioConfig& radio,
                     std::uint64_t seed, double physics_dt)
    : world_(world),
      obstacles_(world.bounds, world.obstacles),
      dt_(physics_dt),
      max_radius_(largest_radius(bodies)),
      // Cells of 4 radii: a collision query touches at most 2 x 2 cells.
      grid_(world.bounds, std::max(1.0, 4.0 * max_radius_), 4 * bodies.size() + 1024),
      radio_(radio, seed, bodies.size(), physics_dt, world.bounds),
      near_min_separation_(std::numeric_limits<double>::infinity()),
      near_min_clearance_(std::numeric_limits<double>::infinity()) {
  bodies_.reserve(bodies.size());
  min_radius_ = max_radius_;
  for (BodySpec& spec : bodies) {
    min_radius_ = std::min(min_radius_, spec.radius);
    BodyState state;
    state.pose = spec.start;
    if (spec.wheels && !spec.car_like)
      state.wheel_loop.emplace(spec.wheels->geometry, spec.wheels->loop);
    state.spec = std::move(spec);
    bodies_.push_back(std::move(state));
  }
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    io_.push_back(std::make_unique<Body>(*this, i, seed));
  positions_.resize(bodies_.size());
  for (std::size_t i = 0; i < bodies_.size(); ++i)
    positions_[i] = {bodies_[i].pose.x, bodies_[i].pose.y};
  grid_.rebuild(positions_);
  detect_collisions();
}

Simulator::~Simulator() = default;

RobotIO& Simulator::io(std::size_t i) {
  return *io_[i];
}

void Simulator::sense(std::size_t i, bool with_scan) {
  io_[i]->sense(with_scan);
}

void Simulator::step() {
  for (auto& body : io_) {
    for (const SwarmMessage& m : body->outbox_) radio_.send(step_, m, positions_);
    body->outbox_.clear();
  }
  integrate();
  ++step_;
  grid_.rebuild(positions_);
  detect_collisions();
  radio_.deliver(step_,
                 [&](std::uint32_t to, const SwarmMessage& m) { io_[to]->arriving_.push_back(m); });
}

void Simulator::integrate() {
  const double t = time();
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    BodyState& b = bodies_[i];
    if (b.stopped) {
      b.wheels = b.realised = {};
      if (b.wheel_loop) b.wheel_loop->reset();
      continue;
    }
    b.wheels = drive(b);
    b.realised = b.wheels;
    for (const Disturbance& d : b.spec.disturbances) {
      if (t >= d.from && t < d.to) {
        b.realised.v += d.v_bias;
        b.realised.w += d.w_bias;
      }
    }
    b.pose = behaviours::integrate_unicycle(b.pose, b.realised, dt_);
    positions_[i] = {b.pose.x, b.pose.y};
  }
}

behaviours::Twist Simulator::drive(BodyState& b) {
  if (b.spec.car_like) {
    const behaviours::Steering s = behaviours::steering_for(b.command, *b.spec.car_like, b.steer);
    b.steer = s.steer;
    return behaviours::twist_of(s, *b.spec.car_like);
  }
  return b.wheel_loop ? b.wheel_loop->step_twist(b.command, dt_) : b.command;
}

void Simulator::detect_collisions() {
  collisions_.clear();
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    BodyState& b = bodies_[i];
    const double r = b.spec.radius;
    const Vec2& p = positions_[i];
    if ((p - b.near_centre).squaredNorm() > kNearRefresh * kNearRefresh) {
      const double reach = r + near_margin + kNearRefresh;
      obstacles_.candidates({p - Vec2(reach, reach), p + Vec2(reach, reach)}, b.near_obstacles);
      b.near_centre = p;
    }
    const ObstacleMap::Nearest hit = obstacles_.nearest_among(p, b.near_obstacles);

    near_min_clearance_ = std::min(near_min_clearance_, hit.distance - r);
    if (hit.distance < r && !bodies_[i].stopped) {
      collisions_.push_back({static_cast<std::uint32_t>(i), -1, hit.index});
      bodies_[i].stopped = true;
    }
    grid_.for_each_near(p, r + max_radius_ + near_margin, [&](std::uint32_t j) {
      if (j <= i) return;
      const double d = (positions_[j] - p).norm();
      near_min_separation_ = std::min(near_min_separation_, d);
      if (d < r + bodies_[j].spec.radius && !(bodies_[i].stopped && bodies_[j].stopped)) {
        collisions_.push_back({static_cast<std::uint32_t>(i), static_cast<int>(j), -1});
        bodies_[i].stopped = bodies_[j].stopped = true;
      }
    });
  }
}

double Simulator::nearest_robot_distance(std::size_t i) const {
  double best = std::numeric_limits<double>::infinity();
  const Vec2& p = positions_[i];
  // Widen the search until the nearest found lies within it.
  for (double r = grid_.cell_size();; r *= 2.0) {
    grid_.for_each_near(p, r, [&](std::uint32_t j) {
      if (j != i) best = std::min(best, (positions_[j] - p).norm());
    });
    if (best <= r || bodies_.size() < 2) return best;
    const Box& b = world_.bounds;
    if (r > (b.max - b.min).norm() + (p - b.min).norm()) return best;
  }
}

double Simulator::clearance(std::size_t i) const {
  return obstacles_.nearest(positions_[i]).distance - bodies_[i].spec.radius;
}

}  // namespace robocoop::environment
