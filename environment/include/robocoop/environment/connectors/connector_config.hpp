#pragma once
// How one robot's body is reached through rosbridge (DESIGN.md §10): its topics and the
// connector's safety limits. The scenario's `connector:` section (per family, or per robot)
// fills it; docs/connector.md has the table of defaults. Both sides use it: the agent's
// RosbridgeRobot subscribes where serve-sim (or the real robot) publishes, and the other way.
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "robocoop/environment/connectors/rosbridge_protocol.hpp"

namespace robocoop::environment::connectors {

struct ConnectorConfig {
  // The robot's namespace: relative topic names are /<ns>/<name>. Empty: the robot's id.
  std::string ns;
  RosVersion ros = RosVersion::ros2;
  // Publish geometry_msgs/TwistStamped rather than Twist (ROS 2 Jazzy's diff_drive_controller).
  bool twist_stamped = false;
  // Topic names: relative ones are under the namespace, absolute ones (leading '/') are not.
  std::string cmd_vel = "cmd_vel";  // geometry_msgs/Twist or TwistStamped, published
  std::string odom = "odom";        // nav_msgs/Odometry, subscribed
  std::string scan = "scan";        // sensor_msgs/LaserScan, subscribed
  std::string compass = "compass";  // std_msgs/Float64 (rad, the heading), subscribed
  // std_msgs/Float64 (rad, the landmark's bearing in the robot's frame), one topic per
  // landmark: <bearing>/<landmark id>, subscribed.
  std::string bearing = "bearing";
  std::string swarm = "/robocoop/swarm";  // std_msgs/String, shared by the fleet
  // The watchdog: no odometry for this long (s, wall clock), or the link down, and the robot
  // is commanded to stop; it resumes on fresh measurements only.
  double timeout = 0.3;
  std::size_t max_frame_bytes = std::size_t{1} << 20;  // larger frames close the connection
  std::size_t max_queue = 1024;                        // frames per direction, oldest dropped
  double backoff_initial = 0.1;                        // s, reconnection back-off, doubling
  double backoff_max = 2.0;                            // s
};

// The topic `name` of a robot in namespace `ns`: absolute names stay as they are.
inline std::string resolve_topic(std::string_view ns, std::string_view name) {
  if (!name.empty() && name.front() == '/') return std::string(name);
  return robot_topic(ns, name);
}

// A robot's topics, resolved in its namespace `ns`: the one place where the agent's body and
// serve-sim (and the scenario's check) agree on them.
struct RobotTopics {
  std::string cmd_vel, odom, scan, compass, swarm;
  std::vector<std::string> bearings;  // one per landmark, in `landmarks` order
};
inline RobotTopics robot_topics(const ConnectorConfig& c, std::string_view ns,
                                std::span<const std::string> landmarks) {
  RobotTopics t{resolve_topic(ns, c.cmd_vel), resolve_topic(ns, c.odom),  resolve_topic(ns, c.scan),
                resolve_topic(ns, c.compass), resolve_topic(ns, c.swarm), {}};
  for (const std::string& id : landmarks)
    t.bearings.push_back(resolve_topic(ns, c.bearing + "/" + id));
  return t;
}

// The type its commands travel as: Twist, or TwistStamped.
inline std::string command_type(const ConnectorConfig& c) {
  return ros_type(c.twist_stamped ? kTwistStampedType : kTwistType, c.ros);
}

}  // namespace robocoop::environment::connectors
