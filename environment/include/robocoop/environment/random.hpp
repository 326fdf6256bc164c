#pragma once
// Deterministic random streams (DESIGN.md §3): one scenario seed; every stream, per agent and
// per purpose, is derived from it by hashing, so results do not depend on the order in which
// streams are used or on the thread that uses them. The generator (xoshiro256++) and the
// normal deviates (Marsaglia's polar method) are written out here, so the numbers are the
// same with every standard library.
#include <cmath>
#include <cstdint>
#include <string_view>

namespace robocoop::environment {

__extension__ using uint128 = unsigned __int128;

enum class Purpose : std::uint64_t {
  odometry = 1,
  compass,
  bearing,
  range,
  radio,
  layout,
  strategy,
  faults,  // injected planner failures (`disturbances: { kind: planner_failure }`)
};

// SplitMix64's finaliser: a bijective mix of 64 bits.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// FNV-1a, for deriving streams from names (groups) rather than indices.
constexpr std::uint64_t hash_name(std::string_view s) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (char c : s) h = (h ^ static_cast<unsigned char>(c)) * 0x100000001b3ULL;
  return h;
}

class Rng {
 public:
  explicit Rng(std::uint64_t seed = 0) {
    for (auto& word : s_) word = seed = mix64(seed);
  }

  // The stream of `purpose` for the agent with index `agent` under scenario seed `seed`.
  // Chained, not combined symmetrically, so that no two (seed, agent, purpose) triples are
  // related by construction.
  static Rng stream(std::uint64_t seed, std::uint64_t agent, Purpose purpose) {
    return Rng(mix64(mix64(mix64(seed) + agent) + static_cast<std::uint64_t>(purpose)));
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Uniform integer in [0, n), n > 0 (Lemire's multiply-shift, bias below 2^-64 n).
  std::uint64_t below(std::uint64_t n) {
    return static_cast<std::uint64_t>((static_cast<uint128>(next()) * n) >> 64);
  }

  bool bernoulli(double p) { return uniform() < p; }

  // Standard normal deviate.
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }
  double normal(double mean, double stddev) { return mean + stddev * normal(); }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace robocoop::environment
