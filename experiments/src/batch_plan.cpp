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
  const auto scenario = r.text("scenario", "the scenario file, relative to this plan", true);
  const SourceLocation scenario_at = r.where("scenario");
  const std::vector<std::uint64_t> seeds = read_seeds(r);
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

  std::filesystem::path path(*scenario);
  if (path.is_relative()) path = std::filesystem::path(file).parent_path() / path;
  plan.scenario_file = path.lexically_normal().string();
  if (!std::filesystem::is_regular_file(plan.scenario_file))
    throw InputError(scenario_at, "no scenario file '" + plan.scenario_file + "'");

  std::size_t points = 1;
  for (const SweepKey& k : sweep) {
    points *= k.values.size();
    if (points * seeds.size() > kMaxRuns)
      throw InputError(r.where("sweep"),
                       "the plan makes more than " + std::to_string(kMaxRuns) + " runs");
  }
  std::vector<std::size_t> digit(sweep.size(), 0);
  for (std::size_t p = 0; p < points; ++p) {
    // The p-th point of the product, first key slowest.
    std::size_t rest = p;
    for (std::size_t k = sweep.size(); k-- > 0;) {
      digit[k] = rest % sweep[k].values.size();
      rest /= sweep[k].values.size();
    }
    LoadOptions options;
    std::vector<const Node*> given;  // the plan's node of each override, by ordinal
    for (std::size_t k = 0; k < sweep.size(); ++k) {
      const Node& v = sweep[k].values[digit[k]];
      options.overrides.push_back(sweep[k].path + "=" + as_override_text(v.yaml));
      given.push_back(&v);
    }
    const std::size_t sweep_count = options.overrides.size();
    options.overrides.insert(options.overrides.end(), fixed.begin(), fixed.end());
    for (std::uint64_t seed : seeds) {
      options.seed = seed;
      BatchRun run;
      run.index = plan.runs.size();
      run.seed = seed;
      run.options = options;
      Scenario scenario;
      try {
        scenario = load_scenario(plan.scenario_file, options);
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
          out.push_back(std::move(d));
        }
        throw InputError(std::move(out));
      }
      // runs.params: the sweep point alone (the record settings are the plan's, for all).
      nlohmann::json params = nlohmann::json::parse(scenario.params_json);
      for (const std::string& f : fixed) params.erase(f.substr(0, f.find('=')));
      run.params_json = params.dump();
      plan.runs.push_back(std::move(run));
    }
  }
  return plan;
}

Scenario load_batch_run(const BatchPlan& plan, const BatchRun& run) {
  Scenario sc = load_scenario(plan.scenario_file, run.options);
  sc.params_json = run.params_json;
  return sc;
}

}  // namespace robocoop::experiments
