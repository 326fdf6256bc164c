// rosbridge v2 protocol frames and messages; see the header for the rules and their sources.
#include "robocoop/environment/connectors/rosbridge_protocol.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace robocoop::environment::connectors {

namespace {

using nlohmann::json;

// Thrown inside this file only; every public decoder turns it into a DecodeError.
struct Failure {
  std::string reason;
};

[[noreturn]] void fail(std::string reason) {
  throw Failure{std::move(reason)};
}

// A reason made safe to log or to put in JSON: nlohmann's parse errors quote the last bytes
// read, which may be invalid UTF-8 or control characters.
DecodeError error(std::string_view reason) {
  constexpr std::size_t kMaxReason = 300;
  std::string out;
  out.reserve(std::min(reason.size(), kMaxReason + 3));
  for (const char c : reason) {
    if (out.size() == kMaxReason) {
      out += "...";
      break;
    }
    out += (c >= 0x20 && c <= 0x7e) ? c : '?';
  }
  return DecodeError{std::move(out)};
}

// Runs a decoder body; whatever it throws becomes a DecodeError.
template <class F>
auto guarded(F&& body) noexcept -> decltype(body()) {
  try {
    return body();
  } catch (const Failure& f) {
    return error(f.reason);
  } catch (const std::exception& e) {
    return error(std::string("internal error: ") + e.what());
  } catch (...) {
    return error("internal error");
  }
}

std::string dump(const json& j) {
  // `replace`: invalid UTF-8 in a string we were given becomes U+FFFD instead of an exception.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

// --- Guarded parsing ---------------------------------------------------------------------------

// Builds the tree from nlohmann's SAX events, so that the depth and size limits and the
// duplicate-key check stop the parse before anything is built past them (nlohmann's own DOM
// parser would build the whole tree first and keep the last of duplicate keys).
class TreeBuilder {
 public:
  bool null() { return put(json(nullptr)); }
  bool boolean(bool b) { return put(json(b)); }
  bool number_integer(json::number_integer_t v) { return put(json(v)); }
  bool number_unsigned(json::number_unsigned_t v) { return put(json(v)); }
  bool number_float(json::number_float_t v, const json::string_t&) { return put(json(v)); }
  bool string(json::string_t& s) { return put(json(std::move(s))); }
  bool binary(json::binary_t&) {  // not produced by the JSON lexer
    error_ = "binary value";
    return false;
  }
  bool start_object(std::size_t) { return open(json::value_t::object); }
  bool start_array(std::size_t) { return open(json::value_t::array); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(json::string_t& k) {
    auto& object = open_.back()->get_ref<json::object_t&>();
    auto [it, inserted] = object.try_emplace(std::move(k));
    if (!inserted) {
      error_ = "duplicate key \"" + excerpt(it->first) + "\"";
      return false;
    }
    slot_ = &it->second;
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const json::exception& e) {
    error_ = e.what();
    return false;
  }

  const std::string& error() const { return error_; }
  json take() { return std::move(root_); }

 private:
  static std::string excerpt(const std::string& s) {
    return s.size() <= 40 ? s : s.substr(0, 40) + "...";  // made ASCII-safe by error()
  }

  json* place(json&& v) {
    if (open_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    json* top = open_.back();
    if (top->is_array()) {
      auto& array = top->get_ref<json::array_t&>();
      array.push_back(std::move(v));
      return &array.back();  // stays valid: the array grows only once this child is closed
    }
    *slot_ = std::move(v);  // the member that key() created
    return slot_;
  }
  bool count() {
    if (++values_ <= kMaxJsonValues) return true;
    error_ = "more than " + std::to_string(kMaxJsonValues) + " values";
    return false;
  }
  bool put(json&& v) {
    if (!count()) return false;
    place(std::move(v));
    return true;
  }
  bool open(json::value_t type) {
    if (!count()) return false;
    if (open_.size() >= static_cast<std::size_t>(kMaxJsonDepth)) {
      error_ = "nesting deeper than " + std::to_string(kMaxJsonDepth) + " levels";
      return false;
    }
    open_.push_back(place(json(type)));
    return true;
  }
  bool close() {
    open_.pop_back();
    return true;
  }

  json root_;
  std::vector<json*> open_;  // the containers being filled, outermost first
  json* slot_ = nullptr;     // the object member awaiting its value
  std::size_t values_ = 0;
  std::string error_;
};

// The text with the non-standard tokens NaN, Infinity and -Infinity outside strings replaced by
// null (see the header: rosbridge for ROS 2 writes them in fixed-size float arrays), or nothing
// when there are none. A replacement cannot make invalid JSON valid: null stands where a value
// stood, and is invalid wherever the token was.
std::optional<std::string> nonfinite_tokens_as_null(std::string_view text) {
  if (text.find_first_of("NI") == std::string_view::npos) return std::nullopt;
  std::string out;
  std::size_t copied = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') {
        ++i;  // the escaped character cannot end the string
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      continue;
    }
    std::size_t length = 0;
    if (c == 'N' && text.substr(i, 3) == "NaN") {
      length = 3;
    } else if (c == 'I' && text.substr(i, 8) == "Infinity") {
      length = 8;
    } else if (c == '-' && text.substr(i, 9) == "-Infinity") {
      length = 9;
    }
    if (length == 0) continue;
    if (out.empty()) out.reserve(text.size() + 16);
    out.append(text.substr(copied, i - copied));
    out += "null";
    copied = i + length;
    i = copied - 1;
  }
  if (copied == 0) return std::nullopt;
  out.append(text.substr(copied));
  return out;
}

json parse(std::string_view text, std::size_t max_bytes) {
  if (text.size() > max_bytes) {
    fail("JSON text of " + std::to_string(text.size()) + " bytes is longer than the limit of " +
         std::to_string(max_bytes));
  }
  const std::optional<std::string> rewritten = nonfinite_tokens_as_null(text);
  const std::string_view input = rewritten ? std::string_view(*rewritten) : text;
  TreeBuilder builder;
  if (!json::sax_parse(input.data(), input.data() + input.size(), &builder)) {
    fail("malformed JSON: " + builder.error());
  }
  return builder.take();
}

// --- Field access, with errors naming the field -------------------------------------------------

// Where a value sits: the message or op it belongs to and the path of the field in it.
struct Where {
  std::string_view what;  // "subscribe", "Odometry", ...
  std::string path;       // "pose.pose.position.x"; empty for the whole message

  Where operator/(std::string_view key) const {
    return {what, path.empty() ? std::string(key) : path + "." + std::string(key)};
  }
  Where at(std::size_t index) const { return {what, path + "[" + std::to_string(index) + "]"}; }
  [[noreturn]] void fail(std::string_view problem) const {
    if (path.empty()) connectors::fail(std::string(what) + ": " + std::string(problem));
    connectors::fail(std::string(what) + ": field '" + path + "' " + std::string(problem));
  }
};

const char* type_name(const json& v) {
  return v.is_null() ? "null" : v.type_name();  // nlohmann's names: "number", "string", ...
}

const json* member(const json& object, std::string_view key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

const json& require(const json& object, const Where& w, std::string_view key) {
  const json* v = member(object, key);
  if (v == nullptr) (w / key).fail("is missing");
  return *v;
}

const json& as_object(const json& v, const Where& w) {
  if (!v.is_object()) w.fail(std::string("must be an object, not ") + type_name(v));
  return v;
}

const json& as_array(const json& v, const Where& w) {
  if (!v.is_array()) w.fail(std::string("must be an array, not ") + type_name(v));
  return v;
}

double as_number(const json& v, const Where& w) {
  // rosbridge sends a non-finite float as null (and we read NaN/Infinity tokens as null).
  if (v.is_null()) w.fail("is null (not finite)");
  if (!v.is_number()) w.fail(std::string("must be a number, not ") + type_name(v));
  const double d = v.get<double>();
  if (!std::isfinite(d)) w.fail("must be finite");  // only from a tree built in code
  return d;
}

std::int64_t as_integer(const json& v, const Where& w, std::int64_t min, std::int64_t max) {
  const auto out_of_range = [&] {
    w.fail("must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  };
  if (!v.is_number_integer()) out_of_range();  // a float, even 3.0, or 1e20: not an integer
  if (v.is_number_unsigned()) {
    // nlohmann parses every non-negative integer as unsigned: both bounds are checked here too.
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(max) || (min > 0 && u < static_cast<std::uint64_t>(min))) {
      out_of_range();
    }
    return static_cast<std::int64_t>(u);
  }
  const auto i = v.get<std::int64_t>();
  if (i < min || i > max) out_of_range();
  return i;
}

const std::string& as_string(const json& v, const Where& w) {
  if (!v.is_string()) w.fail(std::string("must be a string, not ") + type_name(v));
  return v.get_ref<const std::string&>();
}

bool as_bool(const json& v, const Where& w) {
  if (!v.is_boolean()) w.fail(std::string("must be a boolean, not ") + type_name(v));
  return v.get<bool>();
}

double number_at(const json& object, const Where& w, std::string_view key) {
  return as_number(require(object, w, key), w / key);
}

double number_or(const json& object, const Where& w, std::string_view key, double fallback) {
  const json* v = member(object, key);
  return v == nullptr ? fallback : as_number(*v, w / key);
}

const json& object_at(const json& object, const Where& w, std::string_view key) {
  return as_object(require(object, w, key), w / key);
}

const json* object_or_null(const json& object, const Where& w, std::string_view key) {
  const json* v = member(object, key);
  return v == nullptr ? nullptr : &as_object(*v, w / key);
}

// --- Headers and times -------------------------------------------------------------------------

// builtin_interfaces/Time {sec, nanosec} (ROS 2) or ROS 1 time {secs, nsecs}, in seconds.
double decode_time(const json& stamp, const Where& w) {
  as_object(stamp, w);
  const json* sec = member(stamp, "sec");
  const json* secs = member(stamp, "secs");
  const json* nanosec = member(stamp, "nanosec");
  const json* nsecs = member(stamp, "nsecs");
  if (sec != nullptr && secs != nullptr) w.fail("has both sec (ROS 2) and secs (ROS 1)");
  if (nanosec != nullptr && nsecs != nullptr) w.fail("has both nanosec (ROS 2) and nsecs (ROS 1)");
  if (sec == nullptr && secs == nullptr) w.fail("has neither sec (ROS 2) nor secs (ROS 1)");
  // ROS 2 sec is an int32, ROS 1 secs a uint32; both nanosecond fields are uint32.
  constexpr std::int64_t kInt32Min = std::numeric_limits<std::int32_t>::min();
  constexpr std::int64_t kUint32Max = std::numeric_limits<std::uint32_t>::max();
  const std::int64_t s = sec != nullptr ? as_integer(*sec, w / "sec", kInt32Min, kUint32Max)
                                        : as_integer(*secs, w / "secs", kInt32Min, kUint32Max);
  std::int64_t ns = 0;
  if (nanosec != nullptr) ns = as_integer(*nanosec, w / "nanosec", 0, kUint32Max);
  if (nsecs != nullptr) ns = as_integer(*nsecs, w / "nsecs", 0, kUint32Max);
  return static_cast<double>(s) + static_cast<double>(ns) * 1e-9;
}

json encode_time(double t, RosVersion version) {
  // Clamped to what the field holds (ROS 1 uint32 secs, ROS 2 int32 sec), from 0: a negative
  // stamp here means "no measurement yet".
  const double max = version == RosVersion::ros1 ? 4294967295.0 : 2147483647.0;
  if (!(t > 0.0)) t = 0.0;  // NaN too
  if (t > max) t = max;
  double s = std::floor(t);
  auto ns = static_cast<std::int64_t>(std::llround((t - s) * 1e9));
  if (ns >= 1'000'000'000) {
    s += 1.0;
    ns -= 1'000'000'000;
  }
  if (s > max) {
    s = max;
    ns = 999'999'999;
  }
  const auto secs = static_cast<std::int64_t>(s);
  if (version == RosVersion::ros1) return json{{"secs", secs}, {"nsecs", ns}};
  return json{{"sec", secs}, {"nanosec", ns}};
}

json encode_header(std::optional<double> stamp, std::string_view frame_id, RosVersion version) {
  json header = json::object();
  if (version == RosVersion::ros1) header["seq"] = 0;  // rosbridge/roscpp fill it in
  if (stamp) header["stamp"] = encode_time(*stamp, version);
  header["frame_id"] = std::string(frame_id);
  return header;
}

struct Header {
  std::optional<double> stamp;
  std::string frame_id;
};

// std_msgs/Header, either style. `now_ok`: a stamp "now" (rosbridge for ROS 2) reads as none.
Header decode_header(const json& header, const Where& w, bool stamp_required, bool now_ok) {
  as_object(header, w);
  Header h;
  if (const json* seq = member(header, "seq")) {
    as_integer(*seq, w / "seq", 0, std::numeric_limits<std::uint32_t>::max());
  }
  if (const json* frame = member(header, "frame_id"))
    h.frame_id = as_string(*frame, w / "frame_id");
  const json* stamp = member(header, "stamp");
  if (stamp == nullptr) {
    if (stamp_required) (w / "stamp").fail("is missing");
    return h;
  }
  if (now_ok && stamp->is_string() && stamp->get_ref<const std::string&>() == "now") return h;
  h.stamp = decode_time(*stamp, w / "stamp");
  return h;
}

// --- Messages ----------------------------------------------------------------------------------

json vector3(double x, double y, double z) {
  return json{{"x", x}, {"y", y}, {"z", z}};
}

json twist_json(const behaviours::Twist& t) {
  return json{{"linear", vector3(t.v, 0.0, 0.0)}, {"angular", vector3(0.0, 0.0, t.w)}};
}

// A Vector3 whose fields may be missing (0); returns the one component asked for.
double vector3_component(const json* v, const Where& w, std::string_view wanted) {
  if (v == nullptr) return 0.0;
  double out = 0.0;
  for (const std::string_view axis : {"x", "y", "z"}) {
    const double value = number_or(*v, w, axis, 0.0);
    if (axis == wanted) out = value;
  }
  return out;
}

// geometry_msgs/Twist, missing fields 0 (`required`: linear.x and angular.z must be there).
behaviours::Twist decode_twist_at(const json& t, const Where& w, bool required) {
  as_object(t, w);
  const json* linear = required ? &object_at(t, w, "linear") : object_or_null(t, w, "linear");
  const json* angular = required ? &object_at(t, w, "angular") : object_or_null(t, w, "angular");
  if (required) {
    require(*linear, w / "linear", "x");
    require(*angular, w / "angular", "z");
  }
  return {vector3_component(linear, w / "linear", "x"),
          vector3_component(angular, w / "angular", "z")};
}

double finite_or_zero(double x) {
  return std::isfinite(x) ? x : 0.0;
}

json zero_covariance() {
  return json(std::vector<double>(36, 0.0));
}

// --- The swarm payload -------------------------------------------------------------------------

const char* kind_name(behaviours::Section::Kind k) {
  switch (k) {
    case behaviours::Section::Kind::spline:
      return "spline";
    case behaviours::Section::Kind::braking:
      return "braking";
    case behaviours::Section::Kind::turn:
      return "turn";
    case behaviours::Section::Kind::none:
      break;
  }
  return "none";
}

json pose_json(const behaviours::Pose2& p) {
  return json::array({p.x, p.y, p.theta});
}

// A fixed-length array of finite numbers.
template <std::size_t N>
std::array<double, N> numbers_at(const json& object, const Where& w, std::string_view key) {
  const json& a = as_array(require(object, w, key), w / key);
  if (a.size() != N) (w / key).fail("must have " + std::to_string(N) + " elements");
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) out[i] = as_number(a[i], (w / key).at(i));
  return out;
}

behaviours::Pose2 pose_at(const json& object, const Where& w, std::string_view key) {
  const auto p = numbers_at<3>(object, w, key);
  return {p[0], p[1], p[2]};
}

behaviours::Section decode_section(const json& s, const Where& w) {
  using behaviours::Section;
  as_object(s, w);
  Section out;
  const std::string& kind = as_string(require(s, w, "kind"), w / "kind");
  if (kind == "none") {
    out.kind = Section::Kind::none;
  } else if (kind == "spline") {
    out.kind = Section::Kind::spline;
  } else if (kind == "braking") {
    out.kind = Section::Kind::braking;
  } else if (kind == "turn") {
    out.kind = Section::Kind::turn;
  } else {
    (w / "kind").fail("must be none, spline, braking or turn");
  }
  out.start = number_at(s, w, "start");
  out.duration = number_at(s, w, "duration");
  if (out.duration < 0.0) (w / "duration").fail("must not be negative");
  out.count = static_cast<int>(
      as_integer(require(s, w, "count"), w / "count", 0, behaviours::kMaxControlPoints));
  // A spline needs what BSplineBasis needs: 1 <= degree <= kMaxSplineDegree, degree < count.
  const bool spline = out.kind == Section::Kind::spline;
  const std::int64_t max_degree =
      spline ? std::min<std::int64_t>(behaviours::kMaxSplineDegree, out.count - 1)
             : behaviours::kMaxSplineDegree;
  if (spline && max_degree < 1) (w / "count").fail("must be at least 2 for a spline");
  out.degree = static_cast<int>(
      as_integer(require(s, w, "degree"), w / "degree", spline ? 1 : 0, max_degree));
  const Where pw = w / "points";
  const json& points = as_array(require(s, w, "points"), pw);
  if (points.size() != static_cast<std::size_t>(out.count)) pw.fail("must have count elements");
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json& p = as_array(points[i], pw.at(i));
    if (p.size() != 2) pw.at(i).fail("must have 2 elements");
    out.points[i] = {as_number(p[0], pw.at(i).at(0)), as_number(p[1], pw.at(i).at(1))};
  }
  out.from = pose_at(s, w, "from");
  out.v0 = number_at(s, w, "v0");
  out.w0 = number_at(s, w, "w0");
  out.decel = number_at(s, w, "decel");
  out.angle = number_at(s, w, "angle");
  out.rate = number_at(s, w, "rate");
  out.rate_accel = number_at(s, w, "rate_accel");
  out.rests_at_end = as_bool(require(s, w, "rests_at_end"), w / "rests_at_end");
  return out;
}

SwarmMessage decode_swarm(const json& m) {
  const Where w{"SwarmMessage", ""};
  as_object(m, w);
  SwarmMessage out;
  out.sender = static_cast<std::uint32_t>(as_integer(require(m, w, "sender"), w / "sender", 0,
                                                     std::numeric_limits<std::uint32_t>::max()));
  out.stamp = number_at(m, w, "stamp");
  out.pose = pose_at(m, w, "pose");
  const auto twist = numbers_at<2>(m, w, "twist");
  out.twist = {twist[0], twist[1]};
  out.radius = number_at(m, w, "radius");
  if (out.radius < 0.0) (w / "radius").fail("must not be negative");
  out.leader = static_cast<std::int32_t>(as_integer(require(m, w, "leader"), w / "leader", -1,
                                                    std::numeric_limits<std::int32_t>::max()));
  out.satisfaction = number_at(m, w, "satisfaction");
  out.fulfilment = number_at(m, w, "fulfilment");
  out.intuitive = decode_section(require(m, w, "intuitive"), w / "intuitive");
  return out;
}

// --- Frames ------------------------------------------------------------------------------------

// The optional id (spec §1: a string or an integer), as text.
std::optional<std::string> id_of(const json& frame, const Where& w) {
  const json* id = member(frame, "id");
  if (id == nullptr) return std::nullopt;
  if (id->is_string()) return id->get<std::string>();
  if (id->is_number_unsigned()) return std::to_string(id->get<std::uint64_t>());
  if (id->is_number_integer()) return std::to_string(id->get<std::int64_t>());
  (w / "id").fail(std::string("must be a string or an integer, not ") + type_name(*id));
}

std::string topic_of(const json& frame, const Where& w) {
  const std::string& topic = as_string(require(frame, w, "topic"), w / "topic");
  if (topic.empty()) (w / "topic").fail("must not be empty");
  return topic;
}

Frame decode_op(json& frame) {
  if (!frame.is_object())
    fail(std::string("frame: must be a JSON object, not ") + type_name(frame));
  const std::string op = as_string(require(frame, Where{"frame", ""}, "op"), Where{"frame", "op"});
  const Where w{op == "advertise" || op == "unadvertise" || op == "publish" || op == "subscribe" ||
                        op == "unsubscribe"
                    ? std::string_view(op)
                    : std::string_view("frame"),
                ""};
  std::optional<std::string> id = id_of(frame, w);
  if (op == "advertise") {
    std::string topic = topic_of(frame, w);
    std::string type = as_string(require(frame, w, "type"), w / "type");
    if (type.empty()) (w / "type").fail("must not be empty");
    return Advertise{std::move(topic), std::move(type), std::move(id)};
  }
  if (op == "unadvertise") return Unadvertise{topic_of(frame, w), std::move(id)};
  if (op == "unsubscribe") return Unsubscribe{topic_of(frame, w), std::move(id)};
  if (op == "publish") {
    std::string topic = topic_of(frame, w);
    const auto msg = frame.find("msg");
    if (msg == frame.end()) (w / "msg").fail("is missing");
    as_object(*msg, w / "msg");
    return Publish{std::move(topic), std::move(*msg), std::move(id)};
  }
  if (op == "subscribe") {
    Subscribe s;
    s.topic = topic_of(frame, w);
    s.id = std::move(id);
    if (const json* type = member(frame, "type")) {
      const std::string& t = as_string(*type, w / "type");
      if (!t.empty()) s.type = t;  // empty: let the server infer it, as when left off
    }
    if (const json* v = member(frame, "throttle_rate")) {
      s.throttle_rate = as_integer(*v, w / "throttle_rate", 0, kMaxThrottleRateMs);
    }
    if (const json* v = member(frame, "queue_length")) {
      s.queue_length = as_integer(*v, w / "queue_length", 0, kMaxQueueLength);
    }
    if (const json* v = member(frame, "fragment_size")) {
      s.fragment_size =
          as_integer(*v, w / "fragment_size", 1, std::numeric_limits<std::int32_t>::max());
    }
    if (const json* v = member(frame, "compression")) {
      s.compression = as_string(*v, w / "compression");
    }
    return s;
  }
  return UnsupportedOp{op, std::move(id)};
}

json frame_base(std::string_view op, const std::string& topic,
                const std::optional<std::string>& id) {
  json j{{"op", std::string(op)}, {"topic", topic}};
  if (id) j["id"] = *id;
  return j;
}

}  // namespace

// --- Names -------------------------------------------------------------------------------------

std::string ros_type(std::string_view type, RosVersion version) {
  const std::size_t first = type.find('/');
  const std::size_t last = type.rfind('/');
  if (first == std::string_view::npos) return std::string(type);
  if (first != last && type.substr(first + 1, last - first - 1) != "msg") {
    return std::string(type);  // pkg/srv/Type, pkg/action/Type, ...: not a message name
  }
  std::string out(type.substr(0, first));
  out += version == RosVersion::ros1 ? "/" : "/msg/";
  out += type.substr(last + 1);
  return out;
}

std::string robot_topic(std::string_view ns, std::string_view name) {
  std::string out;
  out.reserve(ns.size() + name.size() + 2);
  const auto append = [&out](std::string_view part) {
    if (out.empty() || out.back() != '/') out += '/';
    for (const char c : part) {
      if (c == '/' && out.back() == '/') continue;  // no empty path segments
      out += c;
    }
    if (out.size() > 1 && out.back() == '/') out.pop_back();
  };
  append(ns);
  append(name);
  if (out.size() > 1 && out.back() == '/') out.pop_back();
  return out;
}

// --- Frames ------------------------------------------------------------------------------------

std::string encode(const Advertise& op) {
  json j = frame_base("advertise", op.topic, op.id);
  j["type"] = op.type;
  return dump(j);
}

std::string encode(const Unadvertise& op) {
  return dump(frame_base("unadvertise", op.topic, op.id));
}

std::string encode(const Publish& op) {
  json j = frame_base("publish", op.topic, op.id);
  j["msg"] = op.msg.is_object() ? op.msg : json::object();  // spec §3.2.3: msg is a message
  return dump(j);
}

std::string encode(const Subscribe& op) {
  json j = frame_base("subscribe", op.topic, op.id);
  if (op.type) j["type"] = *op.type;
  j["throttle_rate"] = op.throttle_rate;
  j["queue_length"] = op.queue_length;
  if (op.fragment_size) j["fragment_size"] = *op.fragment_size;
  if (op.compression) j["compression"] = *op.compression;
  return dump(j);
}

std::string encode(const Unsubscribe& op) {
  return dump(frame_base("unsubscribe", op.topic, op.id));
}

Frame decode_frame(std::string_view text) noexcept {
  return guarded([&]() -> Frame {
    json frame = parse(text, kMaxFrameBytes);
    return decode_op(frame);
  });
}

Decoded<nlohmann::json> parse_json(std::string_view text, std::size_t max_bytes) noexcept {
  return guarded([&]() -> Decoded<nlohmann::json> { return parse(text, max_bytes); });
}

// --- Messages ----------------------------------------------------------------------------------

nlohmann::json encode_twist(const behaviours::Twist& twist) {
  return twist_json({finite_or_zero(twist.v), finite_or_zero(twist.w)});
}

Decoded<behaviours::Twist> decode_twist(const nlohmann::json& msg) noexcept {
  return guarded([&]() -> Decoded<behaviours::Twist> {
    return decode_twist_at(msg, Where{"Twist", ""}, false);
  });
}

nlohmann::json encode_twist_stamped(const TwistStampedMessage& msg, RosVersion version) {
  return json{{"header", encode_header(msg.stamp, msg.frame_id, version)},
              {"twist", encode_twist(msg.twist)}};
}

Decoded<TwistStampedMessage> decode_twist_stamped(const nlohmann::json& msg) noexcept {
  return guarded([&]() -> Decoded<TwistStampedMessage> {
    const Where w{"TwistStamped", ""};
    as_object(msg, w);
    TwistStampedMessage out;
    if (const json* header = member(msg, "header")) {
      Header h = decode_header(*header, w / "header", false, true);
      out.stamp = h.stamp;
      out.frame_id = std::move(h.frame_id);
    }
    if (const json* twist = member(msg, "twist"))
      out.twist = decode_twist_at(*twist, w / "twist", false);
    return out;
  });
}

nlohmann::json encode_odometry(const OdometryMessage& msg, RosVersion version) {
  const double half = 0.5 * msg.pose.theta;
  return json{
      {"header", encode_header(msg.stamp, msg.frame_id, version)},
      {"child_frame_id", msg.child_frame_id},
      {"pose",
       {{"pose",
         {{"position", vector3(msg.pose.x, msg.pose.y, 0.0)},
          {"orientation", {{"x", 0.0}, {"y", 0.0}, {"z", std::sin(half)}, {"w", std::cos(half)}}}}},
        {"covariance", zero_covariance()}}},
      {"twist", {{"twist", twist_json(msg.twist)}, {"covariance", zero_covariance()}}}};
}

Decoded<OdometryMessage> decode_odometry(const nlohmann::json& msg) noexcept {
  return guarded([&]() -> Decoded<OdometryMessage> {
    const Where w{"Odometry", ""};
    as_object(msg, w);
    OdometryMessage out;
    Header h = decode_header(object_at(msg, w, "header"), w / "header", true, false);
    out.stamp = *h.stamp;
    out.frame_id = std::move(h.frame_id);
    out.child_frame_id.clear();
    if (const json* child = member(msg, "child_frame_id")) {
      out.child_frame_id = as_string(*child, w / "child_frame_id");
    }
    const Where pw = w / "pose" / "pose";
    const json& pose = object_at(object_at(msg, w, "pose"), w / "pose", "pose");
    const json& position = object_at(pose, pw, "position");
    out.pose.x = number_at(position, pw / "position", "x");
    out.pose.y = number_at(position, pw / "position", "y");
    number_or(position, pw / "position", "z", 0.0);
    const json& q = object_at(pose, pw, "orientation");
    const Where qw = pw / "orientation";
    const double qx = number_at(q, qw, "x");
    const double qy = number_at(q, qw, "y");
    const double qz = number_at(q, qw, "z");
    const double qs = number_at(q, qw, "w");
    // Yaw of the rotation, in a form that does not need a unit quaternion (both arguments
    // scale with its squared norm); a zero quaternion is no rotation at all.
    const double norm2 = qx * qx + qy * qy + qz * qz + qs * qs;
    if (!(norm2 > 1e-12) || !std::isfinite(norm2)) qw.fail("is not a rotation");
    out.pose.theta = std::atan2(2.0 * (qs * qz + qx * qy), qs * qs + qx * qx - qy * qy - qz * qz);
    const json& twist = object_at(object_at(msg, w, "twist"), w / "twist", "twist");
    out.twist = decode_twist_at(twist, w / "twist" / "twist", true);
    return out;
  });
}

nlohmann::json encode_laser_scan(const RangeScan& scan, RosVersion version,
                                 std::string_view frame_id, double range_min) {
  const std::size_t n = scan.ranges.size();
  const double angle_max =
      n == 0 ? scan.angle_min : scan.angle_min + static_cast<double>(n - 1) * scan.angle_increment;
  return json{{"header", encode_header(scan.stamp, frame_id, version)},
              {"angle_min", scan.angle_min},
              {"angle_max", angle_max},
              {"angle_increment", scan.angle_increment},
              {"time_increment", 0.0},
              {"scan_time", 0.0},
              {"range_min", range_min},
              {"range_max", scan.range_max},
              {"ranges", scan.ranges},
              {"intensities", json::array()}};
}

Decoded<RangeScan> decode_laser_scan(const nlohmann::json& msg) noexcept {
  return guarded([&]() -> Decoded<RangeScan> {
    const Where w{"LaserScan", ""};
    as_object(msg, w);
    RangeScan out;
    out.stamp = *decode_header(object_at(msg, w, "header"), w / "header", true, false).stamp;
    // Angles beyond a few turns are not a scan's; the bound also keeps every beam's angle (and
    // the angle_max we encode) finite.
    constexpr double kMaxAngle = 4.0 * std::numbers::pi;
    const auto angle = [&](std::string_view key) {
      const double a = number_at(msg, w, key);
      if (std::abs(a) > kMaxAngle) (w / key).fail("must be within [-4 pi, 4 pi] rad");
      return a;
    };
    out.angle_min = angle("angle_min");
    angle("angle_max");
    out.angle_increment = angle("angle_increment");
    const double range_min = number_at(msg, w, "range_min");
    out.range_max = number_at(msg, w, "range_max");
    if (range_min < 0.0) (w / "range_min").fail("must not be negative");
    if (!(out.range_max > 0.0)) (w / "range_max").fail("must be positive");
    if (range_min > out.range_max) (w / "range_min").fail("must not exceed range_max");
    const json& ranges = as_array(require(msg, w, "ranges"), w / "ranges");
    if (ranges.size() > kMaxScanRanges) {
      (w / "ranges").fail("has more than " + std::to_string(kMaxScanRanges) + " elements");
    }
    out.ranges.reserve(ranges.size());
    for (std::size_t k = 0; k < ranges.size(); ++k) {
      const json& r = ranges[k];
      double range = out.range_max;  // null (NaN, +-inf): no return (REP 117)
      if (r.is_number()) {
        const double d = r.get<double>();
        if (d >= range_min && d <= out.range_max) range = d;  // false for NaN too
      } else if (!r.is_null()) {
        (w / "ranges").at(k).fail(std::string("must be a number or null, not ") + type_name(r));
      }
      out.ranges.push_back(range);
    }
    return out;
  });
}

nlohmann::json encode_float64(double value) {
  return json{{"data", value}};
}

Decoded<double> decode_float64(const nlohmann::json& msg) noexcept {
  return guarded([&]() -> Decoded<double> {
    const Where w{"Float64", ""};
    return number_at(as_object(msg, w), w, "data");
  });
}

std::string encode_swarm_payload(const SwarmMessage& m) {
  const behaviours::Section& s = m.intuitive;
  json points = json::array();
  const int n = std::clamp(s.count, 0, behaviours::kMaxControlPoints);  // a bad count still fails
  for (int i = 0; i < n; ++i) points.push_back(json::array({s.points[i].x(), s.points[i].y()}));
  json section{{"kind", kind_name(s.kind)},
               {"start", s.start},
               {"duration", s.duration},
               {"degree", s.degree},
               {"count", s.count},
               {"points", std::move(points)},
               {"from", pose_json(s.from)},
               {"v0", s.v0},
               {"w0", s.w0},
               {"decel", s.decel},
               {"angle", s.angle},
               {"rate", s.rate},
               {"rate_accel", s.rate_accel},
               {"rests_at_end", s.rests_at_end}};
  return dump(json{{"sender", m.sender},
                   {"stamp", m.stamp},
                   {"pose", pose_json(m.pose)},
                   {"twist", json::array({m.twist.v, m.twist.w})},
                   {"radius", m.radius},
                   {"leader", m.leader},
                   {"satisfaction", m.satisfaction},
                   {"fulfilment", m.fulfilment},
                   {"intuitive", std::move(section)}});
}

Decoded<SwarmMessage> decode_swarm_payload(std::string_view payload) noexcept {
  return guarded([&]() -> Decoded<SwarmMessage> {
    return decode_swarm(parse(payload, kMaxSwarmPayloadBytes));
  });
}

nlohmann::json encode_swarm_message(const SwarmMessage& message) {
  return json{{"data", encode_swarm_payload(message)}};
}

Decoded<SwarmMessage> decode_swarm_message(const nlohmann::json& msg) noexcept {
  return guarded([&]() -> Decoded<SwarmMessage> {
    const Where w{"String", ""};
    const std::string& data = as_string(require(as_object(msg, w), w, "data"), w / "data");
    return decode_swarm(parse(data, kMaxSwarmPayloadBytes));
  });
}

}  // namespace robocoop::environment::connectors
