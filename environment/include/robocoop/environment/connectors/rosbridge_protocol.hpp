#pragma once
// The rosbridge v2 protocol, as plain values and free functions: encoding and decoding of its
// JSON text frames (RobotWebTools rosbridge_suite, ROSBRIDGE_PROTOCOL.md), and of the few ROS
// messages the robot connector exchanges (DESIGN.md §10). No network, no threads, no state: the
// WebSocket client (`robocoop agent`) and server (`robocoop serve-sim`) sit on top of it.
//
// Frames (spec §1, §3.2): a frame is a JSON object with a string `op`; an optional `id`, "an
// arbitrary string or integer" (§1), is kept as text (an integer id becomes its decimal
// spelling, so a subscribe and its unsubscribe still match). Fields this layer does not know
// (roslibjs adds `latch` and `queue_size` to advertise, `latch` to publish) are ignored. An op
// other than the five topic ops decodes to UnsupportedOp, never to an error, so that a server
// can answer or count it (status, call_service, fragment, auth, ...).
//
// Decoding never throws and never trusts its input (it faces the network):
//  - frames longer than kMaxFrameBytes are refused before parsing;
//  - JSON is parsed through nlohmann's SAX interface into a tree built here, which stops at
//    nesting depth kMaxJsonDepth before anything deeper is built (nlohmann 3.11's destructor is
//    iterative, but copy, dump and comparison recurse) and at kMaxJsonValues values, and
//    refuses duplicate keys (RFC 8259 leaves them undefined; nlohmann keeps the last silently);
//  - invalid UTF-8 and numbers that overflow a double (1e999) are parse errors (nlohmann's
//    lexer); integers beyond 64 bits parse as doubles and then fail the integer checks;
//  - every number a decoder returns is finite; a wrong field type is an error naming the field.
// Encoders dump with nlohmann's `replace` error handler, so a string holding invalid UTF-8 (a
// topic from a configuration file) is sent with U+FFFD instead of throwing.
//
// Non-finite floats. JSON has no NaN or infinity. rosbridge maps a non-finite float field to
// null (rosbridge_suite PR #116 and #120, 2014; `_from_inst` in message_conversion.py), but
// float arrays that reach it as NumPy arrays (fixed-size ones such as covariances, in ROS 2)
// skip that mapping and Python's json.dumps writes the bare tokens NaN, Infinity and -Infinity
// (rosbridge_suite issue #916, open since 2024; PR #1319 proposes the fix); rapidjson-based
// bridges write the same tokens when allowed to. So the decoders accept null and, outside
// strings, those three tokens, which are read as null; a null then means "not finite": a
// decode error for a scalar field, "no return" for a laser beam. The encoders write strict
// JSON: nlohmann writes a non-finite double as null, which is what rosbridge itself sends.
//
// ROS 1 and ROS 2. The messages are the same but for std_msgs/Header: ROS 1 sends
// {seq, stamp: {secs, nsecs}, frame_id}, ROS 2 {stamp: {sec, nanosec}, frame_id}. Encoders
// take a RosVersion; decoders accept either time spelling (as rosbridge's own `_to_time_inst`
// does), but not both in one stamp. Type names: ROS 1 "pkg/Type", ROS 2 "pkg/msg/Type"
// (rosbridge for ROS 2 accepts both); see ros_type().
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "robocoop/behaviours/pose.hpp"
#include "robocoop/environment/robot_io.hpp"

namespace robocoop::environment::connectors {

enum class RosVersion { ros1, ros2 };

// Limits on what a peer may send; beyond them a frame is a DecodeError.
inline constexpr std::size_t kMaxFrameBytes = std::size_t{16} << 20;
inline constexpr int kMaxJsonDepth = 64;  // nested arrays and objects
// Values (numbers, strings, ..., arrays and objects) in one JSON text: a 100000-beam scan with
// its intensities is 200000; the limit bounds memory (an empty array costs ~50 bytes for 3 of
// text).
inline constexpr std::size_t kMaxJsonValues = 1'000'000;
inline constexpr std::size_t kMaxScanRanges = 100000;  // beams in one LaserScan
inline constexpr std::int64_t kMaxThrottleRateMs = 3'600'000;
inline constexpr std::int64_t kMaxQueueLength = 10'000;
inline constexpr std::size_t kMaxSwarmPayloadBytes = std::size_t{64} << 10;

// Message type names, ROS 1 spelling.
inline constexpr std::string_view kTwistType = "geometry_msgs/Twist";
inline constexpr std::string_view kTwistStampedType = "geometry_msgs/TwistStamped";
inline constexpr std::string_view kOdometryType = "nav_msgs/Odometry";
inline constexpr std::string_view kLaserScanType = "sensor_msgs/LaserScan";
inline constexpr std::string_view kFloat64Type = "std_msgs/Float64";
inline constexpr std::string_view kStringType = "std_msgs/String";

// A type name spelled for `version`: "pkg/Type" (ROS 1) or "pkg/msg/Type" (ROS 2), whichever
// way it is given. Two names denote the same type when their ROS 1 spellings are equal.
std::string ros_type(std::string_view type, RosVersion version);

// "/<ns>/<name>", "/<name>" for an empty namespace; slashes around the parts are not doubled.
std::string robot_topic(std::string_view ns, std::string_view name);

// Why a decode failed, naming the field. Printable ASCII, at most a few hundred characters (input
// bytes are not echoed raw), so it is safe to log or to send back in a rosbridge status message.
struct DecodeError {
  std::string reason;
  friend bool operator==(const DecodeError&, const DecodeError&) = default;
};

template <class T>
using Decoded = std::variant<T, DecodeError>;

// --- Frames (spec §3.2.1-§3.2.5) ---------------------------------------------------------------

struct Advertise {
  std::string topic;
  std::string type;
  std::optional<std::string> id;
  friend bool operator==(const Advertise&, const Advertise&) = default;
};

struct Unadvertise {
  std::string topic;
  std::optional<std::string> id;
  friend bool operator==(const Unadvertise&, const Unadvertise&) = default;
};

struct Publish {
  std::string topic;
  nlohmann::json msg = nlohmann::json::object();  // always an object
  std::optional<std::string> id;
  friend bool operator==(const Publish&, const Publish&) = default;
};

struct Subscribe {
  std::string topic;
  std::optional<std::string> type;
  std::int64_t throttle_rate = 0;             // ms between messages, 0..kMaxThrottleRateMs
  std::int64_t queue_length = 0;              // 0..kMaxQueueLength, 0 = no queueing
  std::optional<std::int64_t> fragment_size;  // > 0
  std::optional<std::string> compression;     // "none", "png", "cbor", "cbor-raw"
  std::optional<std::string> id;
  friend bool operator==(const Subscribe&, const Subscribe&) = default;
};

struct Unsubscribe {
  std::string topic;
  std::optional<std::string> id;
  friend bool operator==(const Unsubscribe&, const Unsubscribe&) = default;
};

// A well-formed frame with an op this layer does not handle.
struct UnsupportedOp {
  std::string op;
  std::optional<std::string> id;
  friend bool operator==(const UnsupportedOp&, const UnsupportedOp&) = default;
};

using Frame = std::variant<Advertise, Unadvertise, Publish, Subscribe, Unsubscribe, UnsupportedOp,
                           DecodeError>;

std::string encode(const Advertise& op);
std::string encode(const Unadvertise& op);
std::string encode(const Publish& op);
std::string encode(const Subscribe& op);  // throttle_rate and queue_length always written
std::string encode(const Unsubscribe& op);

Frame decode_frame(std::string_view text) noexcept;

// The guarded JSON parser behind every decoder (limits above, NaN/Infinity tokens read as null).
Decoded<nlohmann::json> parse_json(std::string_view text,
                                   std::size_t max_bytes = kMaxFrameBytes) noexcept;

// --- Messages: the `msg` object of a publish ---------------------------------------------------
// Each decoder takes the msg object and never throws. Components the robot does not use must
// still be numbers when present.

// geometry_msgs/Twist: linear.x = v, angular.z = w, the rest 0. A non-finite v or w is sent as
// 0 (stop): rosbridge refuses a null float64 and the robot would keep its previous command.
// Decoding: a missing field is 0, as in rosbridge, which fills a partial message with defaults
// (spec §3.2.3): a client may send {"linear": {"x": 0.2}}.
nlohmann::json encode_twist(const behaviours::Twist& twist);
Decoded<behaviours::Twist> decode_twist(const nlohmann::json& msg) noexcept;

// geometry_msgs/TwistStamped (ROS 2 Jazzy's diff_drive_controller takes only this). Without a
// stamp the header carries only frame_id: rosbridge then stamps the message with its own clock
// (spec §3.2.3), which keeps a controller's command timeout working when the clocks differ.
// Decoding: the header may be missing (stamp empty), and a stamp of "now" (rosbridge for
// ROS 2) is the receiver's clock (stamp empty too).
struct TwistStampedMessage {
  std::optional<double> stamp;  // s
  std::string frame_id;
  behaviours::Twist twist;
  friend bool operator==(const TwistStampedMessage& a, const TwistStampedMessage& b) {
    return a.stamp == b.stamp && a.frame_id == b.frame_id && a.twist.v == b.twist.v &&
           a.twist.w == b.twist.w;
  }
};
nlohmann::json encode_twist_stamped(const TwistStampedMessage& msg, RosVersion version);
Decoded<TwistStampedMessage> decode_twist_stamped(const nlohmann::json& msg) noexcept;

// nav_msgs/Odometry: pose (x, y, yaw of the quaternion) and twist (twist.twist.linear.x,
// angular.z). Decoding needs the header stamp, the position's x and y, the whole orientation
// (not the zero quaternion) and the two twist components: a measurement with a field missing
// comes from a broken sender. Covariances are ignored (they are the fixed-size float arrays in
// which rosbridge for ROS 2 writes bare NaN). Encoding writes zero covariances.
struct OdometryMessage {
  double stamp = 0.0;                        // s
  std::string frame_id = "odom";             // REP 105
  std::string child_frame_id = "base_link";  // REP 105
  behaviours::Pose2 pose;
  behaviours::Twist twist;
  friend bool operator==(const OdometryMessage& a, const OdometryMessage& b) {
    return a.stamp == b.stamp && a.frame_id == b.frame_id && a.child_frame_id == b.child_frame_id &&
           a.pose.x == b.pose.x && a.pose.y == b.pose.y && a.pose.theta == b.pose.theta &&
           a.twist.v == b.twist.v && a.twist.w == b.twist.w;
  }
};
nlohmann::json encode_odometry(const OdometryMessage& msg, RosVersion version);
Decoded<OdometryMessage> decode_odometry(const nlohmann::json& msg) noexcept;

// sensor_msgs/LaserScan <-> RangeScan. Decoding needs the header stamp, angle_min, angle_max,
// angle_increment (finite, within +-4 pi rad), range_min, range_max (finite, 0 <= range_min <=
// range_max, range_max > 0) and ranges (at most kMaxScanRanges). A beam that returns nothing
// reads range_max, as RangeScan wants: null, NaN, +-Infinity, above range_max or below
// range_min. (REP 117 gives -Infinity the meaning "closer than range_min", but rosbridge sends
// every non-finite float as null, so the wire cannot carry it; drivers also write 0 for "no
// return".) Encoding writes angle_max = angle_min + (n - 1) angle_increment, and `range_min`.
nlohmann::json encode_laser_scan(const RangeScan& scan, RosVersion version,
                                 std::string_view frame_id = {}, double range_min = 0.0);
Decoded<RangeScan> decode_laser_scan(const nlohmann::json& msg) noexcept;

// std_msgs/Float64 {data} (compass heading, landmark bearing); data must be finite.
nlohmann::json encode_float64(double value);
Decoded<double> decode_float64(const nlohmann::json& msg) noexcept;

// std_msgs/String {data} carrying a SwarmMessage as compact JSON, every field included:
//   {"sender":3,"stamp":1.5,"pose":[x,y,theta],"twist":[v,w],"radius":0.2,"leader":-1,
//    "satisfaction":1,"fulfilment":0,"intuitive":{"kind":"spline","start":0,"duration":2,
//    "degree":3,"count":n,"points":[[x,y],...n of them],"from":[x,y,theta],"v0":0,"w0":0,
//    "decel":0,"angle":0,"rate":0,"rate_accel":0,"rests_at_end":false}}
// kind is none|spline|braking|turn. Decoding needs every field and checks: numbers finite,
// sender in [0, 2^32), leader in [-1, 2^31), radius >= 0, duration >= 0, 0 <= count <=
// kMaxControlPoints with as many points, and for a spline 1 <= degree <= kMaxSplineDegree and
// degree < count (what BSplineBasis needs), otherwise 0 <= degree <= kMaxSplineDegree. The
// payload is parsed by parse_json with at most kMaxSwarmPayloadBytes.
std::string encode_swarm_payload(const SwarmMessage& message);
Decoded<SwarmMessage> decode_swarm_payload(std::string_view payload) noexcept;
nlohmann::json encode_swarm_message(const SwarmMessage& message);  // {"data": payload}
Decoded<SwarmMessage> decode_swarm_message(const nlohmann::json& msg) noexcept;

}  // namespace robocoop::environment::connectors
