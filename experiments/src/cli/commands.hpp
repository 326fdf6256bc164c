#pragma once
// One function per `robocoop` subcommand (private to experiments/).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace robocoop::experiments {
struct Scenario;
}

namespace robocoop::experiments::cli {

// The scenario a command runs, with its --set overrides and --seed; its warnings printed.
// Throws InputError as load_scenario() does.
Scenario load_command_scenario(const std::string& file, const std::vector<std::string>& sets,
                               std::optional<std::uint64_t> seed);

struct RunArgs {
  std::string scenario;
  std::string db;
  std::string svg;
  std::string html;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
  int threads = 1;
  bool quiet = false;
};
int run_command(const RunArgs& args);

struct CheckArgs {
  std::vector<std::string> files;
  bool explain = false;
  std::string as;  // interactions | matrix, for files of other names
};
int check_command(const CheckArgs& args);

struct BatchArgs {
  std::string plan;
  std::string db;
  int jobs = 0;       // 0: the number of cores
  std::string shard;  // K/N
  bool resume = false;
  bool quiet = false;
};
int batch_command(const BatchArgs& args);

struct MergeArgs {
  std::string out;
  std::vector<std::string> inputs;
  bool quiet = false;
};
int merge_command(const MergeArgs& args);

struct ReportArgs {
  std::string db;
  std::optional<std::int64_t> run;
  std::string svg;   // folder
  std::string csv;   // file
  std::string html;  // file, with run
};
int report_command(const ReportArgs& args);

struct GenerateArgs {
  std::string family;
  std::uint64_t count = 1;
  std::uint64_t seed = 1;
  std::string outdir;
  bool quiet = false;
};
int generate_command(const GenerateArgs& args);

struct AgentArgs {
  std::string scenario;
  std::string id;
  std::string connect;  // ws://HOST:PORT
  std::string db;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
};
int agent_command(const AgentArgs& args);

struct ServeSimArgs {
  std::string scenario;
  std::string listen = "127.0.0.1:9090";
  double speed = 1.0;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
};
int serve_sim_command(const ServeSimArgs& args);

}  // namespace robocoop::experiments::cli
