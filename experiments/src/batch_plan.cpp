#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "config_reader.hpp"
#include "robocoop/experiments/batch.hpp"

namespace robocoop::experiments {

namespace {

using config::MapReader;
using config::Node;

constexpr long long kMaxSeeds = 10'000'000;
constexpr std::size_t kMaxRuns = 10'000'000;

// A value as it will be compared for duplicates: numbers by their value (1 and 1.0 are the
// same run), anything else by its text.
std::string canonical(const YAML::Node& n);

// A sweep value as `--set` text: the scenario loader reads it as it reads the command line.
std::string as_override_text(const YAML::Node& n) {
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

std::string canonical(const YAML::Node& n) {
  if (n.IsScalar()) {
    try {
      const double x = n.as<double>();
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.17g", x);
      return buf;
    } catch (const YAML::Exception&) {
    }
  }
  return as_override_text(n);
}

struct SweepKey {
  std::string path;
  std::vector<Node> values;
};

std::vector<std::uint64_t> read_seeds(MapReader& r) {
  std::vector<std::uint64_t> seeds;
  const Node n = r.raw("seeds");
  r.note_raw("seeds", "list of seeds, or { from, count }", "the seeds of every sweep point", true);
  if (!n.present()) {
    r.error_here("'seeds' is required: a list of seeds, or { from: S, count: N }");
    return seeds;
  }
  if (n.yaml.IsSequence()) {
    if (n.yaml.size() == 0) r.error("seeds", "'seeds' is an empty list");
    for (std::size_t i = 0; i < n.yaml.size(); ++i) {
      const Node item{n.yaml[i], n.origin};
      long long v = -1;
      try {
        v = item.yaml.as<long long>();
      } catch (const YAML::Exception&) {
      }
      if (v < 0) {
        r.context().diag.error(item.where(), "'seeds' items are whole numbers >= 0");
        continue;
      }
      if (std::find(seeds.begin(), seeds.end(), static_cast<std::uint64_t>(v)) != seeds.end())
        r.context().diag.error(item.where(), "'seeds' lists this seed twice");
      seeds.push_back(static_cast<std::uint64_t>(v));
    }
    return seeds;
  }
  MapReader m(r.context(), n, "seeds", "seeds");
  const auto from =
      m.integer("from", 0, std::numeric_limits<long long>::max() / 2, "the first seed", true);
  const auto count = m.integer("count", 1, kMaxSeeds, "how many consecutive seeds", true);
  m.finish();
  if (from && count)
    for (long long k = 0; k < *count; ++k) seeds.push_back(static_cast<std::uint64_t>(*from + k));
  return seeds;
}

std::vector<SweepKey> read_sweep(MapReader& r) {
  std::vector<SweepKey> keys;
  const Node n = r.raw("sweep");
  r.note_raw("sweep", "mapping", "path into the scenario: [values] (a cartesian product)", false);
  if (!n.present()) return keys;
  if (!n.yaml.IsMap()) {
    r.error("sweep", "'sweep' maps paths into the scenario to lists of values");
    return keys;
  }
  for (auto it = n.yaml.begin(); it != n.yaml.end(); ++it) {
    const Node key{it->first, n.origin}, values{it->second, n.origin};
    if (!it->first.IsScalar()) {
      r.context().diag.error(
          key.where(),
          "a 'sweep' key is a path into the scenario, e.g. families.Robot.limits.v_max");
      continue;
    }
    const std::string path = it->first.as<std::string>();
    if (path == "seed") {
      r.context().diag.error(key.where(), "'sweep.seed': the seeds of a batch are its 'seeds'");
      continue;
    }
    if (!values.yaml.IsSequence() || values.yaml.size() == 0) {
      r.context().diag.error(values.present() ? values.where() : key.where(),
                             "'sweep." + path + "' is a non-empty list of values");
      continue;
    }
    SweepKey k{path, {}};
    std::set<std::string> seen;  // two equal values would be the same run twice
    for (std::size_t i = 0; i < values.yaml.size(); ++i) {
      const Node v{values.yaml[i], n.origin};
      if (!seen.insert(canonical(v.yaml)).second)
        r.context().diag.error(v.where(), "'sweep." + path + "' lists this value twice");
      k.values.push_back(v);
    }
    keys.push_back(std::move(k));
  }
  return keys;
}

// The `generate:` entries of a plan: each as `robocoop generate FAMILY --count K --seed S`.
std::vector<GeneratedReference> read_generate(MapReader& r) {
  std::vector<GeneratedReference> out;
  const auto items = config::list_items(r, "generate", false);
  for (std::size_t i = 0; i < items.size(); ++i) {
    MapReader m(r.context(), items[i], "generate." + std::to_string(i), "generate.<index>");
    std::vector<std::string> names;
    for (std::string_view f : generated_families()) names.emplace_back(f);
    const bool given = m.present("family");
    const std::string family =
        m.choice("family", "", names, "a family of generated scenarios (docs/suite.md)");
    const auto count = m.integer("count", 1, 1, 1'000'000, "how many scenarios of the family");
    const auto first = m.integer("seed", 1, 0, std::numeric_limits<long long>::max() / 2,
                                 "the first seed: the scenarios of seeds seed .. seed + count - 1");
    m.finish();
    if (!given) {
      m.error_here("'family' is required: one of cross, swap, pass, corridor, clutter, "
                   "formation, landmark");
      continue;
    }
    if (family.empty()) continue;
    for (long long k = 0; k < count; ++k)
      out.push_back({family, static_cast<std::uint64_t>(first + k)});
  }
  return out;
}

// A scenario setting whose value is a file: a plan's value for it is relative to the plan.
bool names_a_file(const std::string& path) {
  return path == "ioda.interactions" || path == "ioda.matrix";
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

std::optional<Shard> parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == text.size()) return std::nullopt;
  std::size_t k = 0, n = 0;
  try {
    std::size_t used = 0;
    const std::string a = text.substr(0, slash), b = text.substr(slash + 1);
    if (a.find_first_not_of("0123456789") != std::string::npos ||
        b.find_first_not_of("0123456789") != std::string::npos)
      return std::nullopt;
    k = std::stoul(a, &used);
    n = std::stoul(b, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (n == 0 || k >= n) return std::nullopt;
  return Shard{k, n};
}

BatchPlan load_batch_plan(const std::string& file) {
  Diagnostics diag;
  const Node root = config::load_file(file, diag);
  diag.throw_if_any();
  if (!root.yaml.IsMap())
    throw InputError(root.where(),
                     "a batch plan is a YAML mapping that starts with 'robocoop-batch: 1'");
  config::Context ctx{diag, nullptr, nullptr, {}};
  MapReader r(ctx, root, "", "");
  BatchPlan plan;
  plan.file = file;
  plan.text = read_text_file(file);
  if (auto v = r.integer("robocoop-batch", 0, 1000000, "batch plan format version", true);
      v && *v != 1)
    r.error("robocoop-batch", "unsupported batch plan format version " + std::to_string(*v) +
                                  " (this robocoop reads 1)");
  plan.name = r.text("name", "batch name", true).value_or("");
  const bool generates = r.present("generate");
  const auto scenario = r.text("scenario", "the scenario file, relative to this plan (or: generate)", !generates);
  const SourceLocation scenario_at = r.where("scenario");
  r.note_raw("generate", "list of { family, count, seed }",
             "generated scenarios to run instead of a scenario file (docs/suite.md)", false);
  const std::vector<GeneratedReference> generated = read_generate(r);
  if (generates && scenario)
    r.error("generate", "give either 'scenario' or 'generate', not both");
  // A generated scenario runs with its own seed unless the plan gives seeds.
  std::vector<std::uint64_t> seeds;
  if (!generates || r.present("seeds")) {
    seeds = read_seeds(r);
  } else {
    r.note_raw("seeds", "list of seeds, or { from, count }", "the seeds of every sweep point", false);
  }
  const std::vector<SweepKey> sweep = read_sweep(r);
  std::vector<std::string> fixed;  // overrides of every run: the plan's record settings
  {
    MapReader m = r.map("record");
    if (m.present("every")) {
      char every[40];
      std::snprintf(every, sizeof every, "%.17g",
                    m.number("every", 0.1, config::positive(), "pose samples every, s"));
      fixed.push_back(std::string("record.every=") + every);
    }
    plan.record_poses = m.boolean("poses", true, "record the poses table");
    m.finish();
  }
  plan.timeout_s = r.number("timeout", 0.0, config::non_negative(),
                            "wall seconds a run may take before it is recorded failed (0: none)");
  r.finish();
  diag.throw_if_any();

  const std::filesystem::path plan_dir = std::filesystem::path(file).parent_path();
  if (scenario) {
    std::filesystem::path path(*scenario);
    if (path.is_relative()) path = plan_dir / path;
    plan.scenario_file = path.lexically_normal().string();
    if (!std::filesystem::is_regular_file(plan.scenario_file))
      throw InputError(scenario_at, "no scenario file '" + plan.scenario_file + "'");
  }
  // What each run loads: the plan's scenario, or each generated one in turn.
  std::vector<std::optional<GeneratedReference>> sources;
  if (generates) {
    for (const GeneratedReference& g : generated) sources.emplace_back(g);
  } else {
    sources.emplace_back(std::nullopt);
  }

  std::size_t points = 1;
  const std::size_t per_point = generates && seeds.empty() ? 1 : seeds.size();
  for (const SweepKey& k : sweep) {
    points *= k.values.size();
    if (points * per_point * sources.size() > kMaxRuns)
      throw InputError(r.where("sweep"),
                       "the plan makes more than " + std::to_string(kMaxRuns) + " runs");
  }
  if (points * per_point * sources.size() > kMaxRuns)
    throw InputError(r.where("generate"),
                     "the plan makes more than " + std::to_string(kMaxRuns) + " runs");
  std::vector<std::size_t> digit(sweep.size(), 0);
  for (const std::optional<GeneratedReference>& source : sources) {
    std::optional<GeneratedScenario> text;
    if (source) text = generate_scenario(source->family, source->seed);
    for (std::size_t p = 0; p < points; ++p) {
      // The p-th point of the product, first key slowest.
      std::size_t rest = p;
      for (std::size_t k = sweep.size(); k-- > 0;) {
        digit[k] = rest % sweep[k].values.size();
        rest /= sweep[k].values.size();
      }
      LoadOptions options;
      std::vector<const Node*> given;  // the plan's node of each override, by ordinal
      nlohmann::json point = nlohmann::json::object();  // as the plan writes it
      if (source) point["scenario"] = text->name;
      for (std::size_t k = 0; k < sweep.size(); ++k) {
        const Node& v = sweep[k].values[digit[k]];
        std::string value = as_override_text(v.yaml);
        if (names_a_file(sweep[k].path) && v.yaml.IsScalar()) {
          const std::filesystem::path f(v.yaml.Scalar());
          if (f.is_relative()) value = std::filesystem::absolute(plan_dir / f).lexically_normal().string();
        }
        options.overrides.push_back(sweep[k].path + "=" + value);
        given.push_back(&v);
      }
      const std::size_t sweep_count = options.overrides.size();
      options.overrides.insert(options.overrides.end(), fixed.begin(), fixed.end());
      const std::vector<std::uint64_t> run_seeds =
          per_point == seeds.size() ? seeds : std::vector<std::uint64_t>{source->seed};
      for (std::uint64_t seed : run_seeds) {
        options.seed = seed;
        BatchRun run;
        run.index = plan.runs.size();
        run.seed = seed;
        run.options = options;
        run.generated = source;
        Scenario scenario;
        try {
          scenario = text ? load_scenario_text(text->yaml, text->name + ".yaml", options)
                          : load_scenario(plan.scenario_file, options);
        } catch (const InputError& e) {
          // What the scenario refuses of a sweep value is the plan's error, where it gives it.
          std::vector<Diagnostic> out;
          for (Diagnostic d : e.diagnostics()) {
            if (d.where.file == "--set" && d.where.line >= 1 &&
                static_cast<std::size_t>(d.where.line) <= sweep_count) {
              d.message = "sweep '" + sweep[static_cast<std::size_t>(d.where.line) - 1].path +
                          "': " + d.message;
              d.where = given[static_cast<std::size_t>(d.where.line) - 1]->where();
            } else if (d.where.file == "--set") {
              d.where = r.where("record");
            }
            if (text) d.message = "in generated scenario " + text->name + ": " + d.message;
            out.push_back(std::move(d));
          }
          throw InputError(std::move(out));
        }
        // runs.params: the sweep point alone, as the plan writes it (the record settings are
        // the plan's, for all), with a generated run's scenario.
        nlohmann::json params = point;
        const nlohmann::json loaded = nlohmann::json::parse(scenario.params_json);
        for (std::size_t k = 0; k < sweep.size(); ++k) {
          const std::string& key = sweep[k].path;
          if (names_a_file(key) || !loaded.contains(key)) continue;
          params[key] = loaded[key];
        }
        for (std::size_t k = 0; k < sweep.size(); ++k)
          if (names_a_file(sweep[k].path))
            params[sweep[k].path] = sweep[k].values[digit[k]].yaml.Scalar();
        run.params_json = params.dump();
        plan.runs.push_back(std::move(run));
      }
    }
  }
  return plan;
}

Scenario load_batch_run(const BatchPlan& plan, const BatchRun& run) {
  Scenario sc;
  if (run.generated) {
    const GeneratedScenario g = generate_scenario(run.generated->family, run.generated->seed);
    sc = load_scenario_text(g.yaml, g.name + ".yaml", run.options);
  } else {
    sc = load_scenario(plan.scenario_file, run.options);
  }
  sc.params_json = run.params_json;
  return sc;
}

std::string generated_scenario_path(const std::string& db_path, const GeneratedReference& g) {
  const std::filesystem::path dir = std::filesystem::path(db_path).parent_path() / "scenarios";
  return (dir / (g.family + "-" + std::to_string(g.seed) + ".yaml")).string();
}

}  // namespace robocoop::experiments
