#pragma once
// Generated scenarios (`robocoop generate`, docs/suite.md): scenario files that hold only what a
// user writes first — the bounds, the obstacles, one family's `radius` and `limits`, the robots'
// poses and goals (and, for the families that need them, a leader and offsets, or a landmark
// and sensor noise) — everything else left to its default. Each family draws its geometry over
// realistic ranges from its seed alone, so (family, seed) names one scenario for good; starts
// and goals are clear, every goal is reachable, and every file passes `robocoop check`.
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace robocoop::experiments {

// cross, swap, pass, corridor, clutter, formation, landmark.
std::span<const std::string_view> generated_families();
bool is_generated_family(std::string_view family);

struct GeneratedScenario {
  std::string family;
  std::uint64_t seed = 0;
  std::string name;  // <family>-<seed>, also its file name without .yaml
  std::string yaml;  // the scenario file's text
  // Max over the robots with a goal of the straight-line distance over v_max (s).
  double lower_bound_s = 0.0;
};

// The scenario of `family` drawn from `seed`; `family` must be one of generated_families().
GeneratedScenario generate_scenario(std::string_view family, std::uint64_t seed);

// What runs.scenario holds for a generated run, "generate:<family>:<seed>", and back.
std::string generated_reference(std::string_view family, std::uint64_t seed);
struct GeneratedReference {
  std::string family;
  std::uint64_t seed = 0;
};
std::optional<GeneratedReference> parse_generated_reference(std::string_view text);

}  // namespace robocoop::experiments
