// libFuzzer target for the rosbridge protocol decoders: every decode entry point gets the bytes
// (frames, each message decoder on a publish's msg, the swarm payload), none may crash, hang or
// throw, and what decodes must survive encode-then-decode unchanged.
//
//   clang++ -std=c++20 -g -O1 -fsanitize=fuzzer,address,undefined -I environment/include
//     -I behaviours/include -I /usr/include/eigen3 tests/fuzz/fuzz_rosbridge_decode.cpp
//     environment/src/connectors/rosbridge_protocol.cpp -o /tmp/fuzz_rb
//   mkdir -p /tmp/rb_corpus  # new inputs go to the first directory, not the seeds
//   /tmp/fuzz_rb -max_total_time=60 /tmp/rb_corpus tests/fuzz/corpus
//
// With -DROBOCOOP_FUZZ_REPLAY_MAIN (any compiler, no libFuzzer) it builds a main that replays
// the files and directories named on its command line, for CI.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <type_traits>
#include <variant>

#include "robocoop/environment/connectors/rosbridge_protocol.hpp"

namespace {

namespace rb = robocoop::environment::connectors;
using robocoop::environment::RangeScan;
using robocoop::environment::SwarmMessage;

#define FUZZ_CHECK(cond)                                                            \
  do {                                                                              \
    if (!(cond)) {                                                                  \
      std::fprintf(stderr, "%s:%d: check failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                 \
    }                                                                               \
  } while (false)

// The decoded value or null. Keep the Decoded alive while using the pointer.
template <class T>
const T* value_of(const rb::Decoded<T>& d) {
  return std::get_if<T>(&d);
}
template <class T>
const T* value_of(const rb::Decoded<T>&& d) = delete;

bool same(const SwarmMessage& a, const SwarmMessage& b) {
  const auto& s = a.intuitive;
  const auto& t = b.intuitive;
  bool points = s.count == t.count;
  for (int i = 0; points && i < s.count; ++i) points = s.points[i] == t.points[i];
  return a.sender == b.sender && a.stamp == b.stamp && a.pose.x == b.pose.x &&
         a.pose.y == b.pose.y && a.pose.theta == b.pose.theta && a.twist.v == b.twist.v &&
         a.twist.w == b.twist.w && a.radius == b.radius && a.leader == b.leader &&
         a.satisfaction == b.satisfaction && a.fulfilment == b.fulfilment && s.kind == t.kind &&
         s.start == t.start && s.duration == t.duration && s.degree == t.degree && points &&
         s.from.x == t.from.x && s.from.y == t.from.y && s.from.theta == t.from.theta &&
         s.v0 == t.v0 && s.w0 == t.w0 && s.decel == t.decel && s.angle == t.angle &&
         s.rate == t.rate && s.rate_accel == t.rate_accel && s.rests_at_end == t.rests_at_end;
}

void check_swarm(const rb::Decoded<SwarmMessage>& d) {
  if (const SwarmMessage* m = value_of(d)) {
    const auto again = rb::decode_swarm_payload(rb::encode_swarm_payload(*m));
    FUZZ_CHECK(value_of(again) != nullptr && same(*value_of(again), *m));
  }
}

// Each message decoder on a publish's msg; what decodes re-encodes to something that decodes.
void check_messages(const nlohmann::json& msg) {
  const auto twist = rb::decode_twist(msg);
  if (const auto* t = value_of(twist)) {
    const auto again = rb::decode_twist(rb::encode_twist(*t));
    FUZZ_CHECK(value_of(again) && value_of(again)->v == t->v && value_of(again)->w == t->w);
  }
  const auto stamped = rb::decode_twist_stamped(msg);
  if (const auto* t = value_of(stamped)) {
    for (const auto version : {rb::RosVersion::ros1, rb::RosVersion::ros2}) {
      const auto again = rb::decode_twist_stamped(rb::encode_twist_stamped(*t, version));
      FUZZ_CHECK(value_of(again) && value_of(again)->twist.v == t->twist.v);
    }
  }
  const auto odometry = rb::decode_odometry(msg);
  if (const auto* o = value_of(odometry)) {
    for (const auto version : {rb::RosVersion::ros1, rb::RosVersion::ros2}) {
      const auto again = rb::decode_odometry(rb::encode_odometry(*o, version));
      FUZZ_CHECK(value_of(again) && value_of(again)->pose.x == o->pose.x);
    }
  }
  const auto scan = rb::decode_laser_scan(msg);
  if (const auto* s = value_of(scan)) {
    FUZZ_CHECK(s->ranges.size() <= rb::kMaxScanRanges);
    for (const double r : s->ranges) FUZZ_CHECK(r >= 0.0 && r <= s->range_max);
    const auto again = rb::decode_laser_scan(rb::encode_laser_scan(*s, rb::RosVersion::ros2));
    FUZZ_CHECK(value_of(again) && value_of(again)->ranges == s->ranges);
  }
  const auto number = rb::decode_float64(msg);
  if (const auto* d = value_of(number)) {
    const auto again = rb::decode_float64(rb::encode_float64(*d));
    FUZZ_CHECK(value_of(again) && *value_of(again) == *d);
  }
  check_swarm(rb::decode_swarm_message(msg));
}

template <class Op>
void check_op_round_trip(const Op& op) {
  const rb::Frame again = rb::decode_frame(rb::encode(op));
  FUZZ_CHECK(std::holds_alternative<Op>(again) && std::get<Op>(again) == op);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);

  const rb::Frame frame = rb::decode_frame(text);
  std::visit(
      [](const auto& op) {
        using T = std::decay_t<decltype(op)>;
        if constexpr (std::is_same_v<T, rb::DecodeError> || std::is_same_v<T, rb::UnsupportedOp>) {
          // Reasons are safe to put in a JSON status message.
          FUZZ_CHECK(op == op);
          if constexpr (std::is_same_v<T, rb::DecodeError>) {
            for (const char c : op.reason) FUZZ_CHECK(c >= 0x20 && c <= 0x7e);
          }
        } else {
          check_op_round_trip(op);
          if constexpr (std::is_same_v<T, rb::Publish>) check_messages(op.msg);
        }
      },
      frame);

  // Whatever parses dumps without throwing (strings were validated as UTF-8).
  const auto parsed = rb::parse_json(text);
  if (const auto* j = std::get_if<nlohmann::json>(&parsed)) {
    (void)j->dump();
    if (j->is_object()) check_messages(*j);  // the bytes as a bare msg object
  }

  check_swarm(rb::decode_swarm_payload(text));
  return 0;
}

#ifdef ROBOCOOP_FUZZ_REPLAY_MAIN
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

// Replays files (and the files in directories) through the fuzz target, for compilers without
// libFuzzer.
int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const fs::path p(argv[i]);
    if (fs::is_directory(p)) {
      for (const auto& e : fs::recursive_directory_iterator(p)) {
        if (e.is_regular_file()) files.push_back(e.path());
      }
    } else {
      files.push_back(p);
    }
  }
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "cannot read %s\n", f.c_str());
      return 2;
    }
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("replayed %zu inputs\n", files.size());
  return 0;
}
#endif
