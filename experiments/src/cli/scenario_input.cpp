#include <iostream>

#include "commands.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace robocoop::experiments::cli {

Scenario load_command_scenario(const std::string& file, const std::vector<std::string>& sets,
                               std::optional<std::uint64_t> seed) {
  LoadOptions options;
  options.overrides = sets;
  options.seed = seed;
  Scenario sc = load_scenario(file, options);
  for (const Diagnostic& w : sc.warnings) std::cerr << format_diagnostic(w, "warning") << "\n";
  return sc;
}

}  // namespace robocoop::experiments::cli
