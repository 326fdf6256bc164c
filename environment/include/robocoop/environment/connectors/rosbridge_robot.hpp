#pragma once
// One robot's body reached through rosbridge (DESIGN.md §10): the RobotIO of
// `robocoop agent SCENARIO --id R1 --connect ws://HOST:PORT`, against a real robot's
// rosbridge_server or robocoop's serve-sim. The robot's blocks cannot tell it from the simulator.
//
// What it does differently from the simulated body, and why:
//  - Clock. The body's own clock is the stamp of its odometry (ROS time on a real robot,
//    simulated time under serve-sim), so the blocks' periods follow the body. Measurements::time
//    (and every stamp in the measurements) is the *run clock*: that stamp plus an offset, 0
//    until the body's clock jumps (below). It never runs backwards and counts the body's elapsed
//    time, so that the blocks and the scenario's duration see one clock for the whole run. Swarm
//    stamps are the body's clock on the wire (the fleet shares it), the run clock in the inbox
//    and in broadcast(). Before the first odometry the time is 0 and odometry.stamp is -1.
//  - Clock jumps. Any client of a rosbridge server may publish on a robot's odom, and a body's
//    clock restarts (a rebooted robot, a restarted bag or serve-sim). So odometry is taken on
//    the body's clock only when its stamp is newer than the last one, and ahead of the last one
//    by at most the wall time since plus max(1 s, 10 timeouts): a body may run faster than the
//    wall (serve-sim --speed), but not by seconds between two messages. Other odometry is
//    dropped, counted as old_odometry (behind) or future_odometry (ahead): a stray message
//    stamped far off moves nothing. Dropped odometry becomes the body's new clock (event
//    connector_clock_reset) only once the old clock has stopped (nothing taken for `timeout`)
//    while at least 3 dropped messages, consistent with each other by the same rule, came over
//    at least `timeout` s; up to 4 such candidate clocks are followed at once, so strays
//    interleaved with a restarted clock do not hold it back. So a restarted body resumes a
//    timeout after its restart, a forger far off a live clock never takes it over, and a real jump ahead (a body
//    much faster than the wall behind a dropped link) costs a timeout too. The run clock
//    bridges the change with the wall time between the last message of the old clock and the
//    first of the new one: what the body's clock did meanwhile is not known. This guards
//    against mistakes, not attacks: a publisher on `odom` whose stamps stay within the window
//    is taken for the body. Only the server can keep others off the topic (serve-sim reserves
//    it; a shared rosbridge_server needs its authentication).
//  - Ground truth. A connector has no true pose; ground_truth is the odometry pose, the best
//    pose the body reports, so `localisation: ground-truth` means "the body's own odometry".
//  - Known map. When the spec holds the world, obstacles are the known ones whose boundary is
//    within the range sensor's reach of the odometry pose (as the simulator does around the
//    true pose); walls are not obstacles there either.
//  - Radio. The network delivers every swarm message; the scenario's radio model is applied on
//    receipt: a message from farther than `range` (sender's pose in the message, this robot's
//    odometry pose) or drawn lost is dropped. Latency is the network's own. The inbox keeps the
//    newest `max_inbox` messages between reads.
//  - Watchdog, on a monotonic wall clock (not the body's: a stopped body stops its clock too).
//    The robot is stale until its first odometry; later it becomes stale when no odometry is
//    taken for `timeout` s or the link goes down (event connector_timeout). While stale every
//    write() publishes zero, a zero command is published as soon as the link is up and again
//    every `timeout` s (a lossy bridge to the base, or a base that holds its last command, still
//    gets the stop). It resumes (event connector_resumed) only on odometry taken as above,
//    received on an open link: a body that comes back proves it is alive with a fresh
//    measurement.
//  - Compass, bearings and scan taken before the robot went stale are not reported after it:
//    only readings received since are, so that a heading from before a link drop is not taken
//    for the current one.
//
// Never blocks (the WebSocketClient's io thread does the network) and never throws on what a
// peer sends: bad frames and messages are counted per kind and dropped, the last good reading
// kept. Not thread-safe: one control loop owns it.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include "robocoop/environment/connectors/connector_config.hpp"
#include "robocoop/environment/connectors/websocket_client.hpp"
#include "robocoop/environment/obstacle_map.hpp"
#include "robocoop/environment/random.hpp"
#include "robocoop/environment/robot_io.hpp"
#include "robocoop/environment/world.hpp"

namespace robocoop::environment::connectors {

// A clock reading for people, to the millisecond whatever its size: ROS time since the epoch
// would print as 1.73435e+09 by default.
std::string clock_text(double t);

// Something the connector did that belongs in the run's events.
struct ConnectorEvent {
  double t = 0.0;      // s, the robot's run clock (RosbridgeRobot::clock(); -1 before any)
  std::string kind;    // "connector_timeout", "connector_resumed", "connector_clock_reset"
  std::string detail;  // why, for people
};

// The scenario's radio model, applied to each swarm message on receipt.
struct RadioReception {
  double range = std::numeric_limits<double>::infinity();  // m
  double loss = 0.0;                                       // probability, in [0, 1]
  std::uint64_t seed = 0;  // scenario seed: the loss stream is Rng::stream(seed, index, radio)
};

struct RosbridgeRobotSpec {
  std::uint32_t index = 0;  // agent index in the scenario: this robot's SwarmMessage::sender
  std::string id;           // agent id: the namespace when ConnectorConfig::ns is empty
  std::vector<std::string> landmarks;  // landmark ids in world order (BearingReading::landmark)
  // The known map (scenario's `map: known`), or nothing: no obstacles in the measurements.
  std::optional<WorldSpec> world;
  // The range sensor's max range (m): obstacles are looked up within it. 0: the latest scan's
  // range_max.
  double sensor_range = 0.0;
  RadioReception radio;
  std::size_t max_inbox = 1024;  // swarm messages kept between reads; the oldest dropped
  // Monotonic wall clock in seconds for the watchdog; empty: std::chrono::steady_clock.
  std::function<double()> clock;
};

// Link counters and what was dropped, per kind.
struct RosbridgeRobotStats {
  LinkStats link;
  std::uint64_t bad_frames = 0;      // not a rosbridge frame (not JSON, no op, wrong field type)
  std::uint64_t ignored_frames = 0;  // a well-formed op other than a publish on a subscribed topic
  std::uint64_t bad_odometry = 0;    // undecodable message, per topic kind
  std::uint64_t bad_scan = 0;
  std::uint64_t bad_compass = 0;
  std::uint64_t bad_bearing = 0;
  std::uint64_t bad_swarm = 0;
  std::uint64_t old_odometry = 0;     // stamp not newer than the last one: dropped
  std::uint64_t future_odometry = 0;  // stamp implausibly far ahead of the clock: dropped
  std::uint64_t odometry = 0;         // odometry messages taken
  std::uint64_t scans = 0;
  std::uint64_t swarm_delivered = 0;     // into the inbox
  std::uint64_t swarm_own = 0;           // this robot's own messages, echoed back
  std::uint64_t swarm_out_of_range = 0;  // farther than the radio range
  std::uint64_t swarm_lost = 0;          // drawn lost by the loss model
  std::uint64_t swarm_overflow = 0;      // inbox full: the oldest dropped
  std::uint64_t timeouts = 0;            // connector_timeout events
  std::uint64_t resumes = 0;             // connector_resumed events
  std::uint64_t clock_resets = 0;        // connector_clock_reset events
};

class RosbridgeRobot final : public RobotIO {
 public:
  // Starts connecting at once, in the background, with the greeting in place (advertise
  // cmd_vel and the swarm topic; subscribe odom, scan, compass, each landmark's bearing topic
  // and the swarm topic), re-sent on every reconnection. Throws std::invalid_argument on a bad
  // URL, timeout, radio model or limits.
  RosbridgeRobot(std::string url, ConnectorConfig config, RosbridgeRobotSpec spec);
  ~RosbridgeRobot() override;
  RosbridgeRobot(const RosbridgeRobot&) = delete;
  RosbridgeRobot& operator=(const RosbridgeRobot&) = delete;

  // poll(), then the measurements (see the header comment for their meaning here).
  const Measurements& read() override;
  // Publishes cmd_vel: zero when stale or not finite. Twist, or TwistStamped with frame_id
  // base_link and no stamp (rosbridge stamps it with its clock).
  void write(const behaviours::Twist& command) override;
  // Publishes on the swarm topic, with sender = this robot's index.
  void broadcast(const SwarmMessage& message) override;

  // Takes what the link received and runs the watchdog; read() calls it. Never blocks.
  void poll();

  bool stale() const { return stale_; }
  bool has_odometry() const { return has_odometry_; }
  double last_stamp() const { return last_stamp_; }  // s, body's clock; -1 before any odometry
  // s, the run clock of the latest odometry (Measurements::time); -1 before any. Monotone.
  double clock() const { return has_odometry_ ? last_stamp_ + offset_ : -1.0; }
  // The pose of the latest odometry (the world frame, docs/connector.md), without reading.
  const behaviours::Pose2& odometry_pose() const { return pose_; }
  const behaviours::Twist& odometry_twist() const { return odom_twist_; }
  bool connected() const;
  std::vector<ConnectorEvent> take_events();
  RosbridgeRobotStats stats() const;

  // The resolved topic names.
  const std::string& cmd_vel_topic() const { return topics_.cmd_vel; }
  const std::string& odom_topic() const { return topics_.odom; }
  const std::string& swarm_topic() const { return topics_.swarm; }

 private:
  enum class TopicKind { odometry, scan, compass, bearing, swarm };
  struct Route {
    TopicKind kind;
    std::uint32_t landmark = 0;
  };

  std::vector<std::string> greeting() const;
  void handle(Incoming& in, double now);
  void on_odometry(const nlohmann::json& msg, double now);
  bool plausible_after(double stamp, double now, double last, double last_wall) const;
  bool adopt_new_clock(double stamp, double now);
  void on_swarm(const nlohmann::json& msg);
  void watch(double now);
  void go_stale(const std::string& why, double now);
  void forget_readings();
  void publish_command(const behaviours::Twist& command, double now);
  double now() const;

  ConnectorConfig config_;
  RosbridgeRobotSpec spec_;
  RobotTopics topics_;
  std::unordered_map<std::string, Route> routes_;
  std::optional<ObstacleMap> map_;
  Rng loss_rng_;

  // Latest readings.
  bool has_odometry_ = false;
  double last_stamp_ = -1.0;
  behaviours::Pose2 pose_;
  behaviours::Twist odom_twist_;
  std::optional<double> compass_;
  std::vector<std::optional<double>> bearings_;  // per landmark, since the last read
  RangeScan scan_;
  bool scan_is_new_ = false;
  std::deque<SwarmMessage> inbox_;  // the oldest dropped when full: O(1) under a flood

  // The body's clock (see the header comment).
  double offset_ = 0.0;  // run clock = body stamp + offset_
  // Dropped odometry consistent with itself: a new clock, adopted once the old one stopped.
  struct Candidate {
    double first_stamp = 0.0, first_wall = 0.0, last_stamp = 0.0, last_wall = 0.0;
    int count = 0;
  };
  static constexpr std::size_t kMaxClockCandidates = 4;
  std::vector<Candidate> candidates_dropped_;  // at most kMaxClockCandidates

  // Watchdog.
  bool link_up_ = false;  // as the drained opened/closed events tell
  bool stale_ = true;     // true until the first odometry
  double last_odom_wall_ = 0.0;
  double stale_since_ = 0.0;  // wall clock
  double last_command_wall_ = -std::numeric_limits<double>::infinity();
  std::vector<ConnectorEvent> events_;

  RosbridgeRobotStats counters_;
  Measurements m_;
  std::vector<int> candidates_;
  // Declared last, so destroyed first: its io thread is joined before the rest goes.
  std::unique_ptr<WebSocketClient> client_;
};

}  // namespace robocoop::environment::connectors
