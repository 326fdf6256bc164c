#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>

#include "commands.hpp"
#include "robocoop/experiments/batch.hpp"
#include "robocoop/experiments/ioda_files.hpp"
#include "robocoop/experiments/scenario.hpp"
#include "robocoop/interactions/robot_library.hpp"

namespace robocoop::experiments::cli {

namespace {

// A scenario that exercises every section, so that --explain without files can list every
// setting with its default.
const char* const kEverySetting = R"yaml(
robocoop: 1
name: every-setting
world:
  obstacles:
    - { id: O1, circle: { center: [5, 5], radius: 1 } }
    - { id: O2, polygon: [[8, 0], [9, 0], [9, 1]] }
  landmarks:
    - { id: L1, position: [0, 9, 1] }
families:
  Robot: {}
  Car: { model: car-like }
agents:
  - { id: R1, family: Robot, pose: [0, 0, 0], goal: [3, 0] }
  - { id: R2, family: Robot, pose: [-1, 1, 0], leader: R1, offset: [-1, 1] }
  - { group: C, family: Robot, count: 2, layout: circle, center: [-20, -20], radius: 3, goals: antipodal }
  - { group: G, family: Robot, count: 2, layout: grid, origin: [20, -20] }
  - { group: X, family: Robot, count: 2, layout: random, area: { min: [20, 20], max: [25, 25] }, goals: random }
disturbances:
  - { agent: R1, from: 1, to: 2 }
)yaml";

const char* source_name(SettingSource s) {
  switch (s) {
    case SettingSource::file:
      return "file";
    case SettingSource::command_line:
      return "--set";
    default:
      return "default";
  }
}

void print_settings(const SettingsLog& log, bool defaults_only) {
  std::set<std::string> seen;
  for (const SettingRecord& r : log) {
    const std::string& key = defaults_only ? r.pattern : r.path;
    if (!seen.insert(key).second) continue;
    std::string value = defaults_only ? r.default_text : r.value;
    if (value.empty()) value = "(none)";
    std::printf("%-44s = %-22s # %s [%s]", key.c_str(), value.c_str(), r.doc.c_str(),
                r.type.c_str());
    if (!defaults_only) {
      std::printf(" (%s", source_name(r.source));
      if (r.source != SettingSource::default_value && !r.default_text.empty() &&
          r.default_text[0] != '(')

        std::printf("; default %s", r.default_text.c_str());
      std::printf(")");
    }
    std::printf("\n");
  }
}

}  // namespace

namespace {

void print_warnings(const std::vector<Diagnostic>& warnings) {
  for (const Diagnostic& w : warnings) std::cerr << format_diagnostic(w, "warning") << "\n";
}

// Interaction and matrix files checked on their own: the syntax, the interactions named by
// the matrices (when interaction files are given too), and every primitive against the robot
// interaction library. Which families exist is a scenario's business.
int check_ioda_files(const std::vector<std::pair<std::string, std::string>>& files) {
  Diagnostics diag;
  IodaModel model;
  bool have_interactions = false, have_matrix = false;
  for (const auto& [file, kind] : files) {
    if (kind != "interactions") continue;
    read_netlogo_interactions(read_file_text(file, diag), file, model, diag);
    have_interactions = true;
  }
  for (const auto& [file, kind] : files) {
    if (kind != "matrix") continue;
    read_netlogo_matrix(read_file_text(file, diag), file, model, diag);
    have_matrix = true;
  }
  if (diag.empty()) {
    const engine::Family robot = interactions::robot_family("Robot");
    for (std::size_t i = 0; i < model.spec.interactions.size(); ++i) {
      const engine::Interaction& in = model.spec.interactions[i];
      const IodaSources::InteractionAt& at = model.where.interactions[i];
      for (int part = 0; part < 2; ++part) {
        const auto& lines = part == 0 ? in.triggers : in.conditions;
        for (std::size_t l = 0; l < lines.size(); ++l)
          for (std::size_t t = 0; t < lines[l].size(); ++t)
            if (!robot.find_perception(lines[l][t].primitive))
              diag.error((part == 0 ? at.triggers : at.conditions)[l][t],
                         "no robot perception is called '" + lines[l][t].primitive +
                             "' (docs/strategy.md lists them)");
      }
      for (std::size_t t = 0; t < in.actions.size(); ++t)
        if (!robot.find_action(in.actions[t].primitive))
          diag.error(at.actions[t], "no robot action is called '" + in.actions[t].primitive +
                                        "' (docs/strategy.md lists them)");
    }
    for (std::size_t k = 0; k < model.spec.cells.size(); ++k) {
      const engine::Policy& p = model.spec.cells[k].policy;
      if (!p.reporter.empty() && !robot.find_reporter(p.reporter))
        diag.error(model.where.cells[k].policy, "no robot reporter is called '" + p.reporter +
                                                    "' (docs/strategy.md lists them)");
    }
  }
  print_warnings(model.warnings);
  if (!diag.empty()) {
    try {
      diag.throw_if_any();
    } catch (const InputError& e) {
      std::cerr << e.what() << "\n";
    }
    return 2;
  }
  for (const auto& [file, kind] : files) {
    std::printf("%s: ok (%s", file.c_str(), kind.c_str());
    if (kind == "matrix" && !have_interactions)
      std::printf("; interactions not checked: give their file too");
    std::printf(")\n");
  }
  (void)have_matrix;
  return 0;
}

// A YAML file whose first key is `robocoop-batch` (a plan, DESIGN.md §7), not a scenario.
bool is_batch_plan(const std::string& file) {
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const std::size_t at = line.find_first_not_of(" \t");
    if (at == std::string::npos || line[at] == '#') continue;
    return line.compare(at, 15, "robocoop-batch:") == 0;
  }
  return false;
}

}  // namespace

int check_command(const CheckArgs& args) {
  if (args.files.empty()) {
    if (!args.explain) {
      std::cerr
          << "robocoop check: error: no file given (or use --explain to list every setting)\n";
      return 2;
    }
    SettingsLog log;
    LoadOptions options;
    options.log = &log;
    load_scenario_text(kEverySetting, "<defaults>", options);
    std::printf(
        "# Scenario settings (robocoop: 1) and their defaults; <names> are yours to choose.\n");
    print_settings(log, true);
    return 0;
  }
  int status = 0;
  std::vector<std::pair<std::string, std::string>> ioda_files;
  for (const std::string& file : args.files) {
    const std::string ext = std::filesystem::path(file).extension().string();
    std::string kind = ext == ".yaml" || ext == ".yml" ? "scenario"
                       : ext == ".interactions"        ? "interactions"
                       : ext == ".matrix"              ? "matrix"
                                                       : args.as;
    if (kind == "interactions" || kind == "matrix") {
      ioda_files.emplace_back(file, kind);
      continue;
    }
    try {
      if (kind != "scenario")
        throw InputError(
            {file, 1, 1},
            "unknown kind of file '" + ext +
                "': .yaml (scenario), .interactions, .matrix, or --as interactions|matrix");
      if (is_batch_plan(file)) {
        const BatchPlan plan = load_batch_plan(file);
        std::set<std::string> generated;
        for (const BatchRun& r : plan.runs)
          if (r.generated) generated.insert(r.generated->family + ":" + std::to_string(r.generated->seed));
        const std::string of = plan.scenario_file.empty()
                                   ? std::to_string(generated.size()) + " generated scenarios"
                                   : plan.scenario_file;
        std::printf("%s: ok (batch plan '%s', %zu runs of %s)\n", file.c_str(), plan.name.c_str(),
                    plan.runs.size(), of.c_str());
        continue;
      }
      SettingsLog log;
      LoadOptions options;
      options.log = args.explain ? &log : nullptr;
      const Scenario sc = load_scenario(file, options);
      print_warnings(sc.warnings);
      std::printf("%s: ok (scenario '%s', %zu robots)\n", file.c_str(), sc.name.c_str(),
                  sc.agents.size());
      if (args.explain) print_settings(log, false);
    } catch (const InputError& e) {
      std::cerr << e.what() << "\n";
      status = 2;
    }
  }
  if (!ioda_files.empty() && check_ioda_files(ioda_files) != 0) status = 2;
  return status;
}

}  // namespace robocoop::experiments::cli
