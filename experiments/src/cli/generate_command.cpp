#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>

#include "commands.hpp"
#include "robocoop/experiments/diagnostics.hpp"
#include "robocoop/experiments/generate.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace robocoop::experiments::cli {

namespace fs = std::filesystem;

int generate_command(const GenerateArgs& args) {
  if (!is_generated_family(args.family)) {
    std::string known;
    for (std::string_view f : generated_families())
      known += (known.empty() ? "" : ", ") + std::string(f);
    std::cerr << "robocoop: error: unknown scenario family '" << args.family << "' (one of "
              << known << ")\n";
    return 2;
  }
  if (args.seed > std::numeric_limits<std::uint64_t>::max() - args.count) {
    std::cerr << "robocoop: error: --seed + --count overflows\n";
    return 2;
  }
  if (fs::exists(args.outdir) && !fs::is_directory(args.outdir)) {
    std::cerr << args.outdir << ":1:1: error: the output folder is a file\n";
    return 2;
  }
  // Everything is drawn and checked before anything is written.
  std::vector<GeneratedScenario> drawn;
  for (std::uint64_t k = 0; k < args.count; ++k) {
    GeneratedScenario g = generate_scenario(args.family, args.seed + k);
    try {
      load_scenario_text(g.yaml, g.name + ".yaml");
    } catch (const InputError& e) {
      // A generated file that does not load is this program's fault, not the user's.
      std::cerr << "robocoop: error: generated " << g.name << " does not load:\n"
                << e.what() << "\n";
      return 1;
    }
    drawn.push_back(std::move(g));
  }
  fs::create_directories(args.outdir);
  for (const GeneratedScenario& g : drawn) {
    const fs::path path = fs::path(args.outdir) / (g.name + ".yaml");
    std::ofstream out(path, std::ios::binary);
    out << g.yaml;
    out.close();
    if (!out) {
      std::cerr << "robocoop: error: cannot write " << path.string() << "\n";
      return 1;
    }
    if (!args.quiet)
      std::printf("%s  (lower bound %.1f s)\n", path.string().c_str(), g.lower_bound_s);
  }
  return 0;
}

}  // namespace robocoop::experiments::cli
