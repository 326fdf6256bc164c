// The rosbridge v2 protocol layer: op frames, ROS messages as JSON, and decoding hostile input.
#include "robocoop/environment/connectors/rosbridge_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>
#include <variant>

namespace rb = robocoop::environment::connectors;
using nlohmann::json;
using robocoop::behaviours::Section;
using robocoop::environment::RangeScan;
using robocoop::environment::SwarmMessage;

namespace {

// The decoded value, or a test failure with the reason.
template <class T>
T ok(const rb::Decoded<T>& d) {
  if (const auto* e = std::get_if<rb::DecodeError>(&d)) {
    ADD_FAILURE() << "decode failed: " << e->reason;
    return T{};
  }
  return std::get<T>(d);
}

template <class T>
std::string error_of(const rb::Decoded<T>& d) {
  if (const auto* e = std::get_if<rb::DecodeError>(&d)) return e->reason;
  ADD_FAILURE() << "decoded, but an error was expected";
  return {};
}

template <class Op>
Op frame_as(std::string_view text) {
  const rb::Frame f = rb::decode_frame(text);
  if (const auto* e = std::get_if<rb::DecodeError>(&f)) {
    ADD_FAILURE() << "decode failed: " << e->reason;
    return Op{};
  }
  if (const auto* op = std::get_if<Op>(&f)) return *op;
  ADD_FAILURE() << "decoded to another alternative, index " << f.index();
  return Op{};
}

std::string frame_error(std::string_view text) {
  const rb::Frame f = rb::decode_frame(text);
  if (const auto* e = std::get_if<rb::DecodeError>(&f)) return e->reason;
  ADD_FAILURE() << "decoded to alternative " << f.index() << ", but an error was expected";
  return {};
}

// The error names the field: the reason mentions `field`.
#define EXPECT_REASON_HAS(reason, field) \
  EXPECT_NE((reason).find(field), std::string::npos) << (reason)

json publish_msg(std::string_view text) {
  return frame_as<rb::Publish>(text).msg;
}

SwarmMessage sample_swarm() {
  SwarmMessage m;
  m.sender = 7;
  m.stamp = 12.25;
  m.pose = {1.5, -2.0, 0.75};
  m.twist = {0.4, -0.1};
  m.radius = 0.2;
  m.leader = 3;
  m.satisfaction = 0.8;
  m.fulfilment = 0.35;
  m.intuitive.kind = Section::Kind::spline;
  m.intuitive.start = 12.0;
  m.intuitive.duration = 2.0;
  m.intuitive.degree = 3;
  m.intuitive.count = 5;
  for (int i = 0; i < 5; ++i) m.intuitive.points[i] = {0.1 * i + 1.0 / 3.0, -0.2 * i};
  m.intuitive.from = {1.0, 2.0, 0.1};
  m.intuitive.v0 = 0.3;
  m.intuitive.w0 = 0.05;
  m.intuitive.decel = 0.5;
  m.intuitive.angle = -1.0;
  m.intuitive.rate = 1.2;
  m.intuitive.rate_accel = 2.5;
  m.intuitive.rests_at_end = true;
  return m;
}

void expect_same(const SwarmMessage& a, const SwarmMessage& b) {
  EXPECT_EQ(a.sender, b.sender);
  EXPECT_EQ(a.stamp, b.stamp);
  EXPECT_EQ(a.pose.x, b.pose.x);
  EXPECT_EQ(a.pose.y, b.pose.y);
  EXPECT_EQ(a.pose.theta, b.pose.theta);
  EXPECT_EQ(a.twist.v, b.twist.v);
  EXPECT_EQ(a.twist.w, b.twist.w);
  EXPECT_EQ(a.radius, b.radius);
  EXPECT_EQ(a.leader, b.leader);
  EXPECT_EQ(a.satisfaction, b.satisfaction);
  EXPECT_EQ(a.fulfilment, b.fulfilment);
  const Section& s = a.intuitive;
  const Section& t = b.intuitive;
  EXPECT_EQ(s.kind, t.kind);
  EXPECT_EQ(s.start, t.start);
  EXPECT_EQ(s.duration, t.duration);
  EXPECT_EQ(s.degree, t.degree);
  ASSERT_EQ(s.count, t.count);
  for (int i = 0; i < s.count; ++i) {
    EXPECT_EQ(s.points[i].x(), t.points[i].x()) << i;
    EXPECT_EQ(s.points[i].y(), t.points[i].y()) << i;
  }
  EXPECT_EQ(s.from.x, t.from.x);
  EXPECT_EQ(s.from.y, t.from.y);
  EXPECT_EQ(s.from.theta, t.from.theta);
  EXPECT_EQ(s.v0, t.v0);
  EXPECT_EQ(s.w0, t.w0);
  EXPECT_EQ(s.decel, t.decel);
  EXPECT_EQ(s.angle, t.angle);
  EXPECT_EQ(s.rate, t.rate);
  EXPECT_EQ(s.rate_accel, t.rate_accel);
  EXPECT_EQ(s.rests_at_end, t.rests_at_end);
}

// The swarm payload of sample_swarm() as JSON, to edit into broken variants.
json sample_payload() {
  return json::parse(rb::encode_swarm_payload(sample_swarm()));
}

std::string swarm_error(const json& payload) {
  return error_of(rb::decode_swarm_payload(payload.dump()));
}

}  // namespace

// --- Names ---------------------------------------------------------------------------------------

TEST(RosbridgeNames, RobotTopicJoinsWithSingleSlashes) {
  EXPECT_EQ(rb::robot_topic("robot1", "cmd_vel"), "/robot1/cmd_vel");
  EXPECT_EQ(rb::robot_topic("", "scan"), "/scan");
  EXPECT_EQ(rb::robot_topic("/robot1/", "/odom"), "/robot1/odom");
  EXPECT_EQ(rb::robot_topic("/", "odom"), "/odom");
  EXPECT_EQ(rb::robot_topic("swarm//a", "msgs/"), "/swarm/a/msgs");
  EXPECT_EQ(rb::robot_topic("r2", ""), "/r2");
  EXPECT_EQ(rb::robot_topic("", ""), "/");
}

TEST(RosbridgeNames, RosTypeSpellsForEachVersion) {
  using rb::RosVersion;
  EXPECT_EQ(rb::ros_type("geometry_msgs/Twist", RosVersion::ros2), "geometry_msgs/msg/Twist");
  EXPECT_EQ(rb::ros_type("geometry_msgs/msg/Twist", RosVersion::ros1), "geometry_msgs/Twist");
  EXPECT_EQ(rb::ros_type("geometry_msgs/msg/Twist", RosVersion::ros2), "geometry_msgs/msg/Twist");
  EXPECT_EQ(rb::ros_type(rb::kLaserScanType, RosVersion::ros1), "sensor_msgs/LaserScan");
  EXPECT_EQ(rb::ros_type("std_srvs/srv/Empty", RosVersion::ros1), "std_srvs/srv/Empty");
  EXPECT_EQ(rb::ros_type("Header", RosVersion::ros2), "Header");
}

// --- Op frames -----------------------------------------------------------------------------------

TEST(RosbridgeOps, EncodesExactFrames) {
  EXPECT_EQ(json::parse(rb::encode(rb::Advertise{"/r1/cmd_vel", "geometry_msgs/Twist", "a1"})),
            json::parse(R"({"op":"advertise","topic":"/r1/cmd_vel","type":"geometry_msgs/Twist",
                            "id":"a1"})"));
  EXPECT_EQ(json::parse(rb::encode(rb::Unadvertise{"/r1/cmd_vel", std::nullopt})),
            json::parse(R"({"op":"unadvertise","topic":"/r1/cmd_vel"})"));
  EXPECT_EQ(json::parse(rb::encode(rb::Publish{"/r1/cmd_vel", rb::encode_twist({0.5, -0.25}), {}})),
            json::parse(R"({"op":"publish","topic":"/r1/cmd_vel",
                            "msg":{"linear":{"x":0.5,"y":0,"z":0},"angular":{"x":0,"y":0,"z":-0.25}}})"));
  rb::Subscribe s;
  s.topic = "/r1/odom";
  s.type = "nav_msgs/Odometry";
  s.throttle_rate = 100;
  s.queue_length = 1;
  s.id = "sub:odom";
  EXPECT_EQ(json::parse(rb::encode(s)),
            json::parse(R"({"op":"subscribe","topic":"/r1/odom","type":"nav_msgs/Odometry",
                            "throttle_rate":100,"queue_length":1,"id":"sub:odom"})"));
  EXPECT_EQ(json::parse(rb::encode(rb::Unsubscribe{"/r1/odom", "sub:odom"})),
            json::parse(R"({"op":"unsubscribe","topic":"/r1/odom","id":"sub:odom"})"));
}

TEST(RosbridgeOps, EveryOpRoundTrips) {
  const rb::Advertise a{"/r1/cmd_vel", "geometry_msgs/msg/TwistStamped", "advertise:1"};
  EXPECT_EQ(frame_as<rb::Advertise>(rb::encode(a)), a);
  const rb::Unadvertise u{"/r1/cmd_vel", std::nullopt};
  EXPECT_EQ(frame_as<rb::Unadvertise>(rb::encode(u)), u);
  const rb::Publish p{"/swarm", rb::encode_swarm_message(sample_swarm()), "pub:9"};
  EXPECT_EQ(frame_as<rb::Publish>(rb::encode(p)), p);
  rb::Subscribe s;
  s.topic = "/r1/scan";
  s.type = "sensor_msgs/LaserScan";
  s.throttle_rate = 3'600'000;
  s.queue_length = 10'000;
  s.fragment_size = 65536;
  s.compression = "none";
  s.id = "subscribe:/r1/scan:3";
  EXPECT_EQ(frame_as<rb::Subscribe>(rb::encode(s)), s);
  rb::Subscribe bare;
  bare.topic = "/r1/scan";
  EXPECT_EQ(frame_as<rb::Subscribe>(rb::encode(bare)), bare);
  const rb::Unsubscribe un{"/r1/scan", "subscribe:/r1/scan:3"};
  EXPECT_EQ(frame_as<rb::Unsubscribe>(rb::encode(un)), un);
}

TEST(RosbridgeOps, DecodesRoslibjsFrames) {
  // As roslibjs's Topic.subscribe / advertise / publish build them (extra latch, queue_size).
  const auto s = frame_as<rb::Subscribe>(
      R"({"op":"subscribe","id":"subscribe:/robot1/odom:1","type":"nav_msgs/Odometry",
          "topic":"/robot1/odom","compression":"none","throttle_rate":0,"queue_length":0})");
  EXPECT_EQ(s.topic, "/robot1/odom");
  EXPECT_EQ(s.type, "nav_msgs/Odometry");
  EXPECT_EQ(s.id, "subscribe:/robot1/odom:1");
  EXPECT_EQ(s.compression, "none");
  EXPECT_EQ(s.throttle_rate, 0);
  EXPECT_EQ(s.queue_length, 0);
  EXPECT_FALSE(s.fragment_size);
  const auto a = frame_as<rb::Advertise>(
      R"({"op":"advertise","id":"advertise:/robot1/cmd_vel:2","type":"geometry_msgs/Twist",
          "topic":"/robot1/cmd_vel","latch":false,"queue_size":100})");
  EXPECT_EQ(
      a, (rb::Advertise{"/robot1/cmd_vel", "geometry_msgs/Twist", "advertise:/robot1/cmd_vel:2"}));
  const auto p = frame_as<rb::Publish>(
      R"({"op":"publish","id":"publish:/robot1/cmd_vel:3","topic":"/robot1/cmd_vel",
          "msg":{"linear":{"x":0.2,"y":0,"z":0},"angular":{"x":0,"y":0,"z":0.5}},"latch":false})");
  EXPECT_EQ(p.topic, "/robot1/cmd_vel");
  const auto t = ok(rb::decode_twist(p.msg));
  EXPECT_EQ(t.v, 0.2);
  EXPECT_EQ(t.w, 0.5);
}

TEST(RosbridgeOps, IntegerIdIsKeptAsText) {
  EXPECT_EQ(frame_as<rb::Unsubscribe>(R"({"op":"unsubscribe","topic":"/a","id":42})").id, "42");
  EXPECT_EQ(frame_as<rb::Unsubscribe>(R"({"op":"unsubscribe","topic":"/a","id":-3})").id, "-3");
}

TEST(RosbridgeOps, OtherOpsAreUnsupportedNotErrors) {
  for (
      const char* frame : {
          R"({"op":"call_service","service":"/rosapi/topics","id":"call:1","args":{}})",
          R"({"op":"status","level":"error","msg":"Unknown topic"})",
          R"({"op":"set_level","level":"info"})",
          R"({"op":"fragment","id":"f","data":"{\"op\"","num":0,"total":2})",
          R"({"op":"auth","mac":"x","client":"1","dest":"2","rand":"r","t":0,"level":"l","end":0})",
          R"({"op":"png","data":"iVBORw0KGgo="})",
      }) {
    const rb::Frame f = rb::decode_frame(frame);
    ASSERT_TRUE(std::holds_alternative<rb::UnsupportedOp>(f)) << frame;
  }
  EXPECT_EQ(frame_as<rb::UnsupportedOp>(R"({"op":"call_service","id":"c7"})"),
            (rb::UnsupportedOp{"call_service", "c7"}));
}

TEST(RosbridgeOps, RejectsMalformedJson) {
  for (const char* text : {"", "{", R"({"op":"publish",})", R"({"op":'publish'})", "nul",
                           R"({"op":"advertise"} trailing)", "[1,2", R"({"op":"a"}{"op":"b"})",
                           R"({"op":"publish" "topic":"/a"})"}) {
    EXPECT_REASON_HAS(frame_error(text), "malformed JSON");
  }
}

TEST(RosbridgeOps, RejectsFramesThatAreNotOps) {
  EXPECT_REASON_HAS(frame_error("[]"), "must be a JSON object");
  EXPECT_REASON_HAS(frame_error("\"publish\""), "must be a JSON object");
  EXPECT_REASON_HAS(frame_error(R"({"topic":"/a"})"), "'op' is missing");
  EXPECT_REASON_HAS(frame_error(R"({"op":7,"topic":"/a"})"), "'op' must be a string");
}

TEST(RosbridgeOps, RejectsTopicOfWrongType) {
  EXPECT_REASON_HAS(frame_error(R"({"op":"subscribe","topic":5})"), "'topic' must be a string");
  EXPECT_REASON_HAS(frame_error(R"({"op":"advertise","topic":["/a"],"type":"t"})"), "'topic'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"unsubscribe"})"), "'topic' is missing");
  EXPECT_REASON_HAS(frame_error(R"({"op":"unadvertise","topic":""})"), "'topic' must not be empty");
}

TEST(RosbridgeOps, RejectsAdvertiseWithoutType) {
  EXPECT_REASON_HAS(frame_error(R"({"op":"advertise","topic":"/a"})"), "'type' is missing");
  EXPECT_REASON_HAS(frame_error(R"({"op":"advertise","topic":"/a","type":3})"), "'type'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"subscribe","topic":"/a","type":null})"), "'type'");
}

TEST(RosbridgeOps, RejectsBadThrottleRate) {
  for (const char* value : {"-1", "1.5", "100.0", "3600001", "1e20", "18446744073709551616",
                            "\"100\"", "null", "true"}) {
    const std::string frame =
        std::string(R"({"op":"subscribe","topic":"/a","throttle_rate":)") + value + "}";
    EXPECT_REASON_HAS(frame_error(frame), "'throttle_rate'") << value;
  }
}

TEST(RosbridgeOps, RejectsBadQueueLengthAndFragmentSize) {
  EXPECT_REASON_HAS(frame_error(R"({"op":"subscribe","topic":"/a","queue_length":-1})"),
                    "'queue_length'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"subscribe","topic":"/a","queue_length":10001})"),
                    "'queue_length'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"subscribe","topic":"/a","queue_length":2.5})"),
                    "'queue_length'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"subscribe","topic":"/a","fragment_size":0})"),
                    "'fragment_size'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"subscribe","topic":"/a","compression":1})"),
                    "'compression'");
}

TEST(RosbridgeOps, RejectsPublishWhoseMsgIsNotAnObject) {
  EXPECT_REASON_HAS(frame_error(R"({"op":"publish","topic":"/a","msg":[1,2]})"), "'msg'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"publish","topic":"/a","msg":"{}"})"), "'msg'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"publish","topic":"/a","msg":null})"), "'msg'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"publish","topic":"/a"})"), "'msg' is missing");
}

TEST(RosbridgeOps, RejectsIdOfWrongType) {
  EXPECT_REASON_HAS(frame_error(R"({"op":"unsubscribe","topic":"/a","id":true})"), "'id'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"unsubscribe","topic":"/a","id":1.5})"), "'id'");
  EXPECT_REASON_HAS(frame_error(R"({"op":"unsubscribe","topic":"/a","id":{}})"), "'id'");
}

// --- Hostile input -------------------------------------------------------------------------------

TEST(RosbridgeSafety, RejectsDuplicateKeys) {
  EXPECT_REASON_HAS(frame_error(R"({"op":"subscribe","op":"unsubscribe","topic":"/a"})"),
                    "duplicate key \"op\"");
  EXPECT_REASON_HAS(frame_error(R"({"op":"publish","topic":"/a","msg":{"data":1,"data":2}})"),
                    "duplicate key");
}

TEST(RosbridgeSafety, DeepNestingIsRefusedWithoutCrashing) {
  EXPECT_REASON_HAS(frame_error(std::string(100000, '[')), "nesting deeper than 64");
  EXPECT_REASON_HAS(frame_error(std::string(100000, '[') + std::string(100000, ']')),
                    "nesting deeper");
  std::string objects;
  for (int i = 0; i < 100000; ++i) objects += R"({"a":)";
  EXPECT_REASON_HAS(frame_error(objects), "nesting deeper");
  const std::string deep_msg = R"({"op":"publish","topic":"/a","msg":{"x":)" +
                               std::string(200000, '[') + std::string(200000, ']') + "}}";
  EXPECT_REASON_HAS(frame_error(deep_msg), "nesting deeper");
  EXPECT_REASON_HAS(error_of(rb::decode_swarm_payload(std::string(60000, '['))), "nesting");
}

TEST(RosbridgeSafety, DepthLimitIsExact) {
  const auto nested = [](int depth) {
    return std::string(static_cast<std::size_t>(depth), '[') +
           std::string(static_cast<std::size_t>(depth), ']');
  };
  EXPECT_TRUE(std::holds_alternative<json>(rb::parse_json(nested(rb::kMaxJsonDepth))));
  EXPECT_TRUE(
      std::holds_alternative<rb::DecodeError>(rb::parse_json(nested(rb::kMaxJsonDepth + 1))));
  // The publish frame is one level, its msg a second: 62 more fit in the msg.
  const std::string frame =
      R"({"op":"publish","topic":"/a","msg":{"x":)" + nested(rb::kMaxJsonDepth - 2) + "}}";
  EXPECT_TRUE(std::holds_alternative<rb::Publish>(rb::decode_frame(frame)));
  // Brackets inside strings are text, not nesting.
  const std::string topic = "/" + std::string(100000, '[');
  EXPECT_EQ(frame_as<rb::Unsubscribe>(R"({"op":"unsubscribe","topic":")" + topic + "\"}").topic,
            topic);
}

TEST(RosbridgeSafety, RejectsTooManyValues) {
  std::string wide = "[";
  for (std::size_t i = 0; i < rb::kMaxJsonValues; ++i) wide += "[],";
  wide += "0]";
  EXPECT_REASON_HAS(error_of(rb::parse_json(wide)), "more than 1000000 values");
  std::string fits = "[";
  for (std::size_t i = 1; i < rb::kMaxJsonValues - 1; ++i) fits += "0,";
  fits += "0]";
  EXPECT_TRUE(std::holds_alternative<json>(rb::parse_json(fits)));
}

TEST(RosbridgeSafety, RejectsNumbersThatOverflow) {
  EXPECT_REASON_HAS(frame_error(R"({"op":"publish","topic":"/a","msg":{"data":1e999}})"),
                    "malformed JSON");
  EXPECT_REASON_HAS(frame_error(R"({"op":"publish","topic":"/a","msg":{"data":-1e400}})"),
                    "malformed JSON");
  // Beyond 64 bits an integer parses as a double: it is then not an integer.
  EXPECT_REASON_HAS(
      frame_error(R"({"op":"unsubscribe","topic":"/a","id":123456789012345678901234})"), "'id'");
}

TEST(RosbridgeSafety, RejectsInvalidUtf8AndReasonsAreAscii) {
  const std::string bad = std::string(R"({"op":"unsubscribe","topic":"/a)") + "\xff\xfe" + "\"}";
  const std::string reason = frame_error(bad);
  EXPECT_REASON_HAS(reason, "malformed JSON");
  for (const char c : reason) EXPECT_TRUE(c >= 0x20 && c <= 0x7e) << int(c);
  EXPECT_NO_THROW((void)json(reason).dump());
  EXPECT_REASON_HAS(frame_error(std::string(R"({"op":"unsubscribe","topic":"/a\u00)") + "\"}"),
                    "malformed JSON");
  // A lone surrogate escape is not valid UTF-8 once decoded either.
  EXPECT_REASON_HAS(frame_error(R"({"op":"unsubscribe","topic":"\ud800"})"), "malformed JSON");
}

TEST(RosbridgeSafety, EncodingInvalidUtf8DoesNotThrow) {
  const rb::Unsubscribe u{std::string("/r\xff"), std::string("\xc3")};
  std::string text;
  EXPECT_NO_THROW(text = rb::encode(u));
  const auto back = frame_as<rb::Unsubscribe>(text);
  EXPECT_EQ(back.topic, "/r\xef\xbf\xbd");  // U+FFFD
}

TEST(RosbridgeSafety, RejectsOversizedFrames) {
  std::string big = R"({"op":"unsubscribe","topic":"/a","pad":")";
  big += std::string(rb::kMaxFrameBytes, 'x');
  big += "\"}";
  EXPECT_REASON_HAS(frame_error(big), "longer than the limit");
}

TEST(RosbridgeSafety, NonFiniteTokensAreNullOutsideStrings) {
  // What rosbridge for ROS 2 sends for NaN in fixed-size float arrays (issue #916).
  const auto parsed = ok(rb::parse_json(R"([NaN, Infinity, -Infinity, "NaN", "a\"Infinity", 1])"));
  EXPECT_EQ(parsed, json::parse(R"([null, null, null, "NaN", "a\"Infinity", 1])"));
  // Only whole values: these stay errors.
  for (const char* text : {"[NaNa]", "[-NaN]", "[1NaN]", "[Inf]", "[nan]", "[--Infinity]"}) {
    EXPECT_TRUE(std::holds_alternative<rb::DecodeError>(rb::parse_json(text))) << text;
  }
  EXPECT_EQ(frame_as<rb::Unsubscribe>(R"({"op":"unsubscribe","topic":"/NaN/Infinity"})").topic,
            "/NaN/Infinity");
}

// --- Messages ------------------------------------------------------------------------------------

TEST(RosbridgeTwist, RoundTripsAndEncodesExactly) {
  const json j = rb::encode_twist({0.3, -1.25});
  EXPECT_EQ(j,
            json::parse(R"({"linear":{"x":0.3,"y":0,"z":0},"angular":{"x":0,"y":0,"z":-1.25}})"));
  const auto t = ok(rb::decode_twist(j));
  EXPECT_EQ(t.v, 0.3);
  EXPECT_EQ(t.w, -1.25);
}

TEST(RosbridgeTwist, NonFiniteCommandIsSentAsStop) {
  const auto t = ok(rb::decode_twist(rb::encode_twist({std::nan(""), INFINITY})));
  EXPECT_EQ(t.v, 0.0);
  EXPECT_EQ(t.w, 0.0);
}

TEST(RosbridgeTwist, MissingFieldsAreZero) {
  const auto t = ok(rb::decode_twist(json::parse(R"({"linear":{"x":0.2}})")));
  EXPECT_EQ(t.v, 0.2);
  EXPECT_EQ(t.w, 0.0);
  const auto z = ok(rb::decode_twist(json::object()));
  EXPECT_EQ(z.v, 0.0);
}

TEST(RosbridgeTwist, RejectsWrongTypesAndNonFinite) {
  EXPECT_REASON_HAS(error_of(rb::decode_twist(json::parse(R"({"linear":{"x":"fast"}})"))),
                    "'linear.x'");
  EXPECT_REASON_HAS(error_of(rb::decode_twist(json::parse(R"({"linear":{"x":0,"y":true}})"))),
                    "'linear.y'");
  EXPECT_REASON_HAS(error_of(rb::decode_twist(json::parse(R"({"angular":{"z":null}})"))),
                    "'angular.z' is null");
  EXPECT_REASON_HAS(error_of(rb::decode_twist(json::parse(R"({"angular":[0,0,1]})"))),
                    "'angular' must be an object");
  EXPECT_REASON_HAS(error_of(rb::decode_twist(json::array())), "Twist");
  json nan_in_tree = rb::encode_twist({1.0, 0.0});
  nan_in_tree["linear"]["x"] = std::nan("");  // a tree built in code, not parsed
  EXPECT_REASON_HAS(error_of(rb::decode_twist(nan_in_tree)), "'linear.x'");
}

TEST(RosbridgeTwistStamped, EncodesBothHeaderStyles) {
  const rb::TwistStampedMessage m{12.5, "base_link", {0.1, 0.2}};
  EXPECT_EQ(rb::encode_twist_stamped(m, rb::RosVersion::ros2), json::parse(R"({
      "header":{"stamp":{"sec":12,"nanosec":500000000},"frame_id":"base_link"},
      "twist":{"linear":{"x":0.1,"y":0,"z":0},"angular":{"x":0,"y":0,"z":0.2}}})"));
  EXPECT_EQ(rb::encode_twist_stamped(m, rb::RosVersion::ros1), json::parse(R"({
      "header":{"seq":0,"stamp":{"secs":12,"nsecs":500000000},"frame_id":"base_link"},
      "twist":{"linear":{"x":0.1,"y":0,"z":0},"angular":{"x":0,"y":0,"z":0.2}}})"));
  // No stamp: rosbridge stamps it with its own clock.
  const json unstamped =
      rb::encode_twist_stamped({std::nullopt, "", {0.1, 0.2}}, rb::RosVersion::ros2);
  EXPECT_EQ(unstamped["header"], json::parse(R"({"frame_id":""})"));
}

TEST(RosbridgeTwistStamped, RoundTripsInBothVersions) {
  for (const auto version : {rb::RosVersion::ros1, rb::RosVersion::ros2}) {
    const rb::TwistStampedMessage m{1700000000.25, "base_link", {-0.3, 0.9}};
    const auto back = ok(rb::decode_twist_stamped(rb::encode_twist_stamped(m, version)));
    EXPECT_EQ(back, m);
    const rb::TwistStampedMessage unstamped{std::nullopt, "", {0.5, 0.0}};
    EXPECT_EQ(ok(rb::decode_twist_stamped(rb::encode_twist_stamped(unstamped, version))),
              unstamped);
  }
}

TEST(RosbridgeTwistStamped, AcceptsAbsentHeaderAndNow) {
  const auto a = ok(rb::decode_twist_stamped(json::parse(R"({"twist":{"linear":{"x":0.2}}})")));
  EXPECT_FALSE(a.stamp);
  EXPECT_EQ(a.twist.v, 0.2);
  const auto b = ok(rb::decode_twist_stamped(
      json::parse(R"({"header":{"stamp":"now","frame_id":"f"},"twist":{"angular":{"z":1}}})")));
  EXPECT_FALSE(b.stamp);
  EXPECT_EQ(b.frame_id, "f");
  EXPECT_EQ(b.twist.w, 1.0);
}

TEST(RosbridgeTwistStamped, RejectsBadHeaders) {
  EXPECT_REASON_HAS(
      error_of(rb::decode_twist_stamped(json::parse(R"({"header":{"stamp":{"sec":1,"secs":1}}})"))),
      "both sec");
  EXPECT_REASON_HAS(error_of(rb::decode_twist_stamped(
                        json::parse(R"({"header":{"stamp":{"sec":"1","nanosec":0}}})"))),
                    "'header.stamp.sec'");
  EXPECT_REASON_HAS(error_of(rb::decode_twist_stamped(
                        json::parse(R"({"header":{"stamp":{"sec":1,"nanosec":-5}}})"))),
                    "'header.stamp.nanosec'");
  EXPECT_REASON_HAS(
      error_of(rb::decode_twist_stamped(json::parse(R"({"header":{"stamp":{"sec":1.5}}})"))),
      "'header.stamp.sec'");
  EXPECT_REASON_HAS(
      error_of(rb::decode_twist_stamped(json::parse(R"({"header":{"stamp":{"nanosec":1}}})"))),
      "neither sec");
  EXPECT_REASON_HAS(error_of(rb::decode_twist_stamped(json::parse(R"({"header":{"frame_id":3}})"))),
                    "'header.frame_id'");
  EXPECT_REASON_HAS(error_of(rb::decode_twist_stamped(json::parse(R"({"header":[]})"))),
                    "'header'");
}

TEST(RosbridgeOdometry, DecodesARos2Frame) {
  // As rosbridge_server (ROS 2) sends it: Python's json.dumps spacing, ROS 2 header, and bare NaN
  // in the fixed-size covariance arrays.
  const std::string cov =
      "[NaN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, NaN, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, "
      "0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, "
      "0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, Infinity]";
  const std::string frame =
      R"({"op": "publish", "topic": "/robot1/odom", "msg": {"header": {"stamp": {"sec": 1718000000, "nanosec": 250000000}, "frame_id": "odom"}, "child_frame_id": "base_footprint", "pose": {"pose": {"position": {"x": 1.5, "y": -0.5, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.3826834323650898, "w": 0.9238795325112867}}, "covariance": )" +
      cov +
      R"(}, "twist": {"twist": {"linear": {"x": 0.22, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": -0.4}}, "covariance": )" +
      cov + "}}}";
  const auto p = frame_as<rb::Publish>(frame);
  EXPECT_EQ(p.topic, "/robot1/odom");
  const auto o = ok(rb::decode_odometry(p.msg));
  EXPECT_DOUBLE_EQ(o.stamp, 1718000000.25);
  EXPECT_EQ(o.frame_id, "odom");
  EXPECT_EQ(o.child_frame_id, "base_footprint");
  EXPECT_EQ(o.pose.x, 1.5);
  EXPECT_EQ(o.pose.y, -0.5);
  EXPECT_NEAR(o.pose.theta, std::numbers::pi / 4, 1e-12);
  EXPECT_EQ(o.twist.v, 0.22);
  EXPECT_EQ(o.twist.w, -0.4);
}

TEST(RosbridgeOdometry, DecodesARos1Frame) {
  const json msg = publish_msg(
      R"({"op": "publish", "topic": "/odom", "msg": {"header": {"seq": 4411, "stamp": {"secs": 559, "nsecs": 366000000}, "frame_id": "odom"}, "child_frame_id": "base_link", "pose": {"pose": {"position": {"x": -2.0, "y": 3.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 1.0, "w": 0.0}}, "covariance": [0.0]}, "twist": {"twist": {"linear": {"x": 0.0, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": 0.1}}, "covariance": []}}})");
  const auto o = ok(rb::decode_odometry(msg));
  EXPECT_DOUBLE_EQ(o.stamp, 559.366);
  EXPECT_NEAR(std::abs(o.pose.theta), std::numbers::pi, 1e-12);
  EXPECT_EQ(o.twist.w, 0.1);
}

TEST(RosbridgeOdometry, RoundTripsInBothVersions) {
  for (const auto version : {rb::RosVersion::ros1, rb::RosVersion::ros2}) {
    rb::OdometryMessage m;
    m.stamp = 42.125;
    m.pose = {3.0, -4.0, -2.5};
    m.twist = {0.5, 0.25};
    const json j = rb::encode_odometry(m, version);
    EXPECT_EQ(j["pose"]["covariance"].size(), 36u);
    const auto back = ok(rb::decode_odometry(j));
    EXPECT_EQ(back.stamp, m.stamp);
    EXPECT_EQ(back.frame_id, "odom");
    EXPECT_EQ(back.child_frame_id, "base_link");
    EXPECT_EQ(back.pose.x, m.pose.x);
    EXPECT_EQ(back.pose.y, m.pose.y);
    EXPECT_NEAR(back.pose.theta, m.pose.theta, 1e-12);
    EXPECT_EQ(back.twist.v, m.twist.v);
    EXPECT_EQ(back.twist.w, m.twist.w);
  }
}

TEST(RosbridgeOdometry, RejectsMissingAndBadFields) {
  rb::OdometryMessage m;
  const json good = rb::encode_odometry(m, rb::RosVersion::ros2);
  {
    json j = good;
    j["pose"]["pose"]["position"].erase("x");
    EXPECT_REASON_HAS(error_of(rb::decode_odometry(j)), "'pose.pose.position.x' is missing");
  }
  {
    json j = good;
    j["pose"]["pose"]["position"]["y"] = nullptr;
    EXPECT_REASON_HAS(error_of(rb::decode_odometry(j)), "'pose.pose.position.y' is null");
  }
  {
    json j = good;
    j["pose"]["pose"]["orientation"] = json::parse(R"({"x":0,"y":0,"z":0,"w":0})");
    EXPECT_REASON_HAS(error_of(rb::decode_odometry(j)), "not a rotation");
  }
  {
    json j = good;
    j.erase("header");
    EXPECT_REASON_HAS(error_of(rb::decode_odometry(j)), "'header' is missing");
  }
  {
    json j = good;
    j["header"].erase("stamp");
    EXPECT_REASON_HAS(error_of(rb::decode_odometry(j)), "'header.stamp' is missing");
  }
  {
    json j = good;
    j["twist"]["twist"]["angular"].erase("z");
    EXPECT_REASON_HAS(error_of(rb::decode_odometry(j)), "'twist.twist.angular.z' is missing");
  }
  {
    json j = good;
    j["twist"]["twist"]["linear"]["y"] = "0";
    EXPECT_REASON_HAS(error_of(rb::decode_odometry(j)), "'twist.twist.linear.y'");
  }
  {
    json j = good;
    j["pose"] = 3;
    EXPECT_REASON_HAS(error_of(rb::decode_odometry(j)), "'pose' must be an object");
  }
}

TEST(RosbridgeLaserScan, DecodesARos2FrameWithNoReturns) {
  // ROS 2 rosbridge sends NaN/inf beams of a float32[] as null; tolerate the bare tokens too.
  const json msg = publish_msg(
      R"({"op": "publish", "topic": "/robot1/scan", "msg": {"header": {"stamp": {"sec": 10, "nanosec": 5}, "frame_id": "base_scan"}, "angle_min": -1.5, "angle_max": 1.5, "angle_increment": 0.5, "time_increment": 0.0, "scan_time": 0.2, "range_min": 0.12, "range_max": 3.5, "ranges": [1.0, null, 0.05, 4.2, NaN, Infinity, -Infinity], "intensities": []}})");
  const RangeScan s = ok(rb::decode_laser_scan(msg));
  EXPECT_DOUBLE_EQ(s.stamp, 10.000000005);
  EXPECT_EQ(s.angle_min, -1.5);
  EXPECT_EQ(s.angle_increment, 0.5);
  EXPECT_EQ(s.range_max, 3.5);
  EXPECT_EQ(s.ranges, (std::vector<double>{1.0, 3.5, 3.5, 3.5, 3.5, 3.5, 3.5}));
}

TEST(RosbridgeLaserScan, DecodesARos1Frame) {
  const json msg = publish_msg(
      R"({"op": "publish", "topic": "/scan", "msg": {"header": {"seq": 456, "stamp": {"secs": 559, "nsecs": 366000000}, "frame_id": "laser"}, "angle_min": -2.35619997978, "angle_max": 2.35619997978, "angle_increment": 0.00655410299078, "time_increment": 0.0, "scan_time": 0.0, "range_min": 0.0399999991059, "range_max": 20.0, "ranges": [null, 2.614379405975342, 20, 0], "intensities": [0.0, 0.0, 0.0, 0.0]}})");
  const RangeScan s = ok(rb::decode_laser_scan(msg));
  EXPECT_DOUBLE_EQ(s.stamp, 559.366);
  EXPECT_EQ(s.ranges, (std::vector<double>{20.0, 2.614379405975342, 20.0, 20.0}));
}

TEST(RosbridgeLaserScan, RoundTrips) {
  RangeScan scan;
  scan.stamp = 3.75;
  scan.angle_min = -std::numbers::pi;
  scan.angle_increment = 2 * std::numbers::pi / 24;
  scan.range_max = 3.0;
  for (int k = 0; k < 24; ++k) scan.ranges.push_back(k % 5 == 0 ? 3.0 : 0.1 + 0.1 * k);
  for (const auto version : {rb::RosVersion::ros1, rb::RosVersion::ros2}) {
    const json j = rb::encode_laser_scan(scan, version, "laser", 0.05);
    EXPECT_DOUBLE_EQ(j["angle_max"].get<double>(), -std::numbers::pi + 23 * scan.angle_increment);
    EXPECT_EQ(j["range_min"], 0.05);
    EXPECT_EQ(j["header"]["frame_id"], "laser");
    const RangeScan back = ok(rb::decode_laser_scan(j));
    EXPECT_EQ(back.stamp, scan.stamp);
    EXPECT_EQ(back.angle_min, scan.angle_min);
    EXPECT_EQ(back.angle_increment, scan.angle_increment);
    EXPECT_EQ(back.range_max, scan.range_max);
    EXPECT_EQ(back.ranges, scan.ranges);
  }
}

TEST(RosbridgeLaserScan, InfiniteBeamIsEncodedAsNullAndReadsRangeMax) {
  RangeScan scan;
  scan.stamp = 1.0;
  scan.angle_increment = 0.1;
  scan.range_max = 2.0;
  scan.ranges = {1.0, INFINITY};
  const json j = rb::encode_laser_scan(scan, rb::RosVersion::ros2);
  EXPECT_EQ(json::parse(j.dump())["ranges"], json::parse("[1.0, null]"));
  EXPECT_EQ(ok(rb::decode_laser_scan(json::parse(j.dump()))).ranges,
            (std::vector<double>{1.0, 2.0}));
}

TEST(RosbridgeLaserScan, RejectsOversizedRanges) {
  RangeScan scan;
  scan.stamp = 0.0;
  scan.angle_increment = 1e-4;
  scan.range_max = 5.0;
  scan.ranges.assign(rb::kMaxScanRanges, 1.0);
  EXPECT_EQ(
      ok(rb::decode_laser_scan(rb::encode_laser_scan(scan, rb::RosVersion::ros2))).ranges.size(),
      rb::kMaxScanRanges);
  scan.ranges.push_back(1.0);
  EXPECT_REASON_HAS(
      error_of(rb::decode_laser_scan(rb::encode_laser_scan(scan, rb::RosVersion::ros2))),
      "'ranges' has more than 100000");
}

TEST(RosbridgeLaserScan, RejectsBadFields) {
  RangeScan scan;
  scan.stamp = 0.0;
  scan.angle_increment = 0.1;
  scan.range_max = 5.0;
  scan.ranges = {1.0, 2.0};
  const json good = rb::encode_laser_scan(scan, rb::RosVersion::ros2);
  const auto with = [&](const char* key, json value) {
    json j = good;
    j[key] = std::move(value);
    return error_of(rb::decode_laser_scan(j));
  };
  EXPECT_REASON_HAS(with("ranges", json::parse(R"([1.0, "2.0"])")), "'ranges[1]'");
  EXPECT_REASON_HAS(with("ranges", json::parse(R"([[1.0]])")), "'ranges[0]'");
  EXPECT_REASON_HAS(with("ranges", json::object()), "'ranges' must be an array");
  EXPECT_REASON_HAS(with("range_max", nullptr), "'range_max' is null");
  EXPECT_REASON_HAS(with("range_max", 0), "'range_max' must be positive");
  EXPECT_REASON_HAS(with("range_min", 6.0), "'range_min' must not exceed");
  EXPECT_REASON_HAS(with("range_min", -1.0), "'range_min' must not be negative");
  EXPECT_REASON_HAS(with("angle_increment", "0.1"), "'angle_increment'");
  EXPECT_REASON_HAS(with("angle_min", nullptr), "'angle_min'");
  EXPECT_REASON_HAS(with("angle_increment", 1e308), "'angle_increment' must be within");
  EXPECT_REASON_HAS(with("angle_max", -13.0), "'angle_max' must be within");
  json no_ranges = good;
  no_ranges.erase("ranges");
  EXPECT_REASON_HAS(error_of(rb::decode_laser_scan(no_ranges)), "'ranges' is missing");
}

TEST(RosbridgeFloat64, RoundTripsAndRejectsNonFinite) {
  EXPECT_EQ(rb::encode_float64(-0.5), json::parse(R"({"data":-0.5})"));
  EXPECT_EQ(ok(rb::decode_float64(rb::encode_float64(1.0 / 3.0))), 1.0 / 3.0);
  EXPECT_EQ(ok(rb::decode_float64(json::parse(R"({"data":2})"))), 2.0);
  // A NaN heading reaches us as null (or as a bare NaN token from some bridges).
  EXPECT_REASON_HAS(error_of(rb::decode_float64(json::parse(rb::encode_float64(NAN).dump()))),
                    "'data' is null");
  EXPECT_REASON_HAS(error_of(rb::decode_float64(
                        publish_msg(R"({"op":"publish","topic":"/c","msg":{"data":NaN}})"))),
                    "'data' is null");
  EXPECT_REASON_HAS(error_of(rb::decode_float64(json::parse(R"({"data":"1"})"))), "'data'");
  EXPECT_REASON_HAS(error_of(rb::decode_float64(json::object())), "'data' is missing");
  EXPECT_REASON_HAS(error_of(rb::decode_float64(json(1.0))), "Float64");
}

// --- Swarm messages ------------------------------------------------------------------------------

TEST(RosbridgeSwarm, EncodesExactPayload) {
  SwarmMessage m;
  m.sender = 2;
  m.stamp = 1.5;
  m.pose = {1, 2, 0.5};
  m.twist = {0.25, -0.5};
  m.radius = 0.2;
  m.intuitive.kind = Section::Kind::spline;
  m.intuitive.degree = 1;
  m.intuitive.count = 2;
  m.intuitive.duration = 2.0;
  m.intuitive.points[0] = {0, 0};
  m.intuitive.points[1] = {1, 0};
  m.intuitive.points[2] = {9, 9};  // beyond count: not sent
  const std::string payload = rb::encode_swarm_payload(m);
  EXPECT_EQ(payload.find(' '), std::string::npos) << "compact JSON";
  EXPECT_EQ(json::parse(payload), json::parse(R"({
      "sender":2,"stamp":1.5,"pose":[1,2,0.5],"twist":[0.25,-0.5],"radius":0.2,"leader":-1,
      "satisfaction":1,"fulfilment":0,
      "intuitive":{"kind":"spline","start":0,"duration":2,"degree":1,"count":2,
                   "points":[[0,0],[1,0]],"from":[0,0,0],"v0":0,"w0":0,"decel":0,"angle":0,
                   "rate":0,"rate_accel":0,"rests_at_end":false}})"));
  EXPECT_EQ(rb::encode_swarm_message(m), (json{{"data", payload}}));
}

TEST(RosbridgeSwarm, RoundTripsEveryKind) {
  SwarmMessage m = sample_swarm();
  expect_same(ok(rb::decode_swarm_payload(rb::encode_swarm_payload(m))), m);
  expect_same(ok(rb::decode_swarm_message(rb::encode_swarm_message(m))), m);
  m.intuitive.count = robocoop::behaviours::kMaxControlPoints;
  m.intuitive.degree = robocoop::behaviours::kMaxSplineDegree;
  for (int i = 0; i < m.intuitive.count; ++i) m.intuitive.points[i] = {i * 0.7, -i * 1e-9};
  expect_same(ok(rb::decode_swarm_payload(rb::encode_swarm_payload(m))), m);
  for (const auto kind : {Section::Kind::none, Section::Kind::braking, Section::Kind::turn}) {
    SwarmMessage k = sample_swarm();
    k.intuitive.kind = kind;
    k.intuitive.count = 0;
    k.leader = -1;
    k.sender = 4294967295u;
    expect_same(ok(rb::decode_swarm_payload(rb::encode_swarm_payload(k))), k);
  }
  // Through a whole publish frame, as it travels on the swarm topic.
  const rb::Publish p{"/swarm", rb::encode_swarm_message(sample_swarm()), std::nullopt};
  expect_same(ok(rb::decode_swarm_message(frame_as<rb::Publish>(rb::encode(p)).msg)),
              sample_swarm());
}

TEST(RosbridgeSwarm, RejectsBadSectionFields) {
  const auto edit = [](auto change) {
    json j = sample_payload();
    change(j["intuitive"]);
    return swarm_error(j);
  };
  EXPECT_REASON_HAS(edit([](json& s) { s["kind"] = "loop"; }), "'intuitive.kind'");
  EXPECT_REASON_HAS(edit([](json& s) { s["kind"] = 1; }), "'intuitive.kind'");
  EXPECT_REASON_HAS(edit([](json& s) { s["count"] = 17; }), "'intuitive.count'");
  EXPECT_REASON_HAS(edit([](json& s) { s["count"] = -1; }), "'intuitive.count'");
  EXPECT_REASON_HAS(edit([](json& s) { s["count"] = 4; }), "'intuitive.points' must have count");
  EXPECT_REASON_HAS(edit([](json& s) { s["degree"] = 5; }), "'intuitive.degree'");  // count 5
  EXPECT_REASON_HAS(edit([](json& s) { s["degree"] = 0; }), "'intuitive.degree'");
  EXPECT_REASON_HAS(edit([](json& s) { s["degree"] = 2.5; }), "'intuitive.degree'");
  EXPECT_REASON_HAS(edit([](json& s) {
                      s["count"] = 1;
                      s["points"] = json::parse("[[0,0]]");
                    }),
                    "at least 2 for a spline");
  EXPECT_REASON_HAS(edit([](json& s) { s["points"][2] = json::parse("[1]"); }),
                    "'intuitive.points[2]'");
  EXPECT_REASON_HAS(edit([](json& s) { s["points"][3][1] = nullptr; }),
                    "'intuitive.points[3][1]' is null");
  EXPECT_REASON_HAS(edit([](json& s) { s["duration"] = -1.0; }), "'intuitive.duration'");
  EXPECT_REASON_HAS(edit([](json& s) { s["from"] = json::parse("[0,0]"); }), "'intuitive.from'");
  EXPECT_REASON_HAS(edit([](json& s) { s["rests_at_end"] = 1; }), "'intuitive.rests_at_end'");
  EXPECT_REASON_HAS(edit([](json& s) { s.erase("rate_accel"); }),
                    "'intuitive.rate_accel' is missing");
  // Not a spline: count and degree need only be sane.
  EXPECT_REASON_HAS(edit([](json& s) {
                      s["kind"] = "braking";
                      s["degree"] = 6;
                    }),
                    "'intuitive.degree'");
}

TEST(RosbridgeSwarm, RejectsBadMessageFields) {
  const auto edit = [](const char* key, json value) {
    json j = sample_payload();
    j[key] = std::move(value);
    return swarm_error(j);
  };
  EXPECT_REASON_HAS(edit("sender", -1), "'sender'");
  EXPECT_REASON_HAS(edit("sender", 1.0), "'sender'");
  EXPECT_REASON_HAS(edit("sender", 4294967296LL), "'sender'");
  EXPECT_REASON_HAS(edit("sender", "7"), "'sender'");
  EXPECT_REASON_HAS(edit("leader", -2), "'leader'");
  EXPECT_REASON_HAS(edit("stamp", nullptr), "'stamp' is null");
  EXPECT_REASON_HAS(edit("pose", json::parse("[1,2]")), "'pose' must have 3");
  EXPECT_REASON_HAS(edit("twist", json::parse("[1,null]")), "'twist[1]'");
  EXPECT_REASON_HAS(edit("radius", -0.1), "'radius'");
  EXPECT_REASON_HAS(edit("satisfaction", true), "'satisfaction'");
  EXPECT_REASON_HAS(edit("intuitive", json::array()), "'intuitive' must be an object");
  json missing = sample_payload();
  missing.erase("fulfilment");
  EXPECT_REASON_HAS(swarm_error(missing), "'fulfilment' is missing");
  EXPECT_REASON_HAS(error_of(rb::decode_swarm_payload("[]")), "SwarmMessage");
}

TEST(RosbridgeSwarm, EmbeddedJsonHasTheSameSafetyRules) {
  const auto in_string = [](const std::string& payload) {
    return error_of(rb::decode_swarm_message(json{{"data", payload}}));
  };
  std::string text = rb::encode_swarm_payload(sample_swarm());
  EXPECT_REASON_HAS(in_string(text.substr(0, text.size() - 1)), "malformed JSON");
  std::string overflow = text;
  overflow.replace(overflow.find("12.25"), 5, "1e999");
  EXPECT_REASON_HAS(in_string(overflow), "malformed JSON");
  std::string nan_stamp = text;
  nan_stamp.replace(nan_stamp.find("12.25"), 5, "NaN");
  EXPECT_REASON_HAS(in_string(nan_stamp), "'stamp' is null");
  EXPECT_REASON_HAS(in_string(R"({"sender":1,"sender":2})"), "duplicate key");
  EXPECT_REASON_HAS(in_string(std::string(1000, '[')), "nesting deeper");
  EXPECT_REASON_HAS(in_string(text + std::string(rb::kMaxSwarmPayloadBytes, ' ')),
                    "longer than the limit");
  EXPECT_REASON_HAS(error_of(rb::decode_swarm_message(json::parse(R"({"data":5})"))), "'data'");
  EXPECT_REASON_HAS(error_of(rb::decode_swarm_message(json::object())), "'data' is missing");
}
