#pragma once
// One function per `robocoop` subcommand (private to experiments/).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace robocoop::experiments::cli {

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

}  // namespace robocoop::experiments::cli
