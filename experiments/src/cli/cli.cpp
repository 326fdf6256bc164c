#include <CLI/CLI.hpp>

#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "robocoop/experiments/cli.hpp"

namespace robocoop::experiments {

int run_cli(int argc, char** argv) {
  CLI::App app{"robocoop: autonomous navigation of swarms of cooperative mobile robots"};
  app.set_version_flag("--version", std::string("robocoop ") + ROBOCOOP_VERSION);
  app.require_subcommand(1);

  cli::RunArgs run;
  CLI::App* run_cmd = app.add_subcommand("run", "run one scenario; prints a metric summary table");
  run_cmd->add_option("scenario", run.scenario, "scenario file (YAML, robocoop: 1)")->required();
  run_cmd->add_option("--db", run.db, "SQLite results database (created, or appended to)");
  run_cmd->add_option("--svg", run.svg, "write the trajectories as an SVG plot");
  run_cmd->add_option("--html", run.html, "write a self-contained HTML replay of the run");
  run_cmd->add_option("--seed", run.seed, "replace the scenario's seed");
  run_cmd->add_option("--set", run.sets, "override a setting: path=value (repeatable)")
      ->type_size(1)
      ->allow_extra_args(false);
  run_cmd
      ->add_option("--threads", run.threads,
                   "threads for the robots' blocks (results do not depend on it)")
      ->check(CLI::Range(1, 256));
  run_cmd->add_flag("--quiet", run.quiet, "do not print the summary table");

  cli::BatchArgs batch;
  CLI::App* batch_cmd = app.add_subcommand(
      "batch", "run a batch plan (seeds x sweep) into one database, several runs at a time");
  batch_cmd->add_option("plan", batch.plan, "batch plan file (YAML, robocoop-batch: 1)")
      ->required();
  batch_cmd->add_option("--db", batch.db, "SQLite results database (created, or appended to)")
      ->required();
  batch_cmd->add_option("-j,--jobs", batch.jobs, "runs at a time (default: the number of cores)")
      ->check(CLI::Range(1, 1024));
  batch_cmd->add_option("--shard", batch.shard,
                        "K/N: only every N-th run, from the K-th (0 <= K < N); default from "
                        "SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT when set");
  batch_cmd->add_flag("--resume", batch.resume,
                      "continue this plan's latest batch in the database: run only what is not "
                      "done");
  batch_cmd->add_flag("--quiet", batch.quiet, "no progress line, no summary");

  cli::MergeArgs merge;
  CLI::App* merge_cmd = app.add_subcommand(
      "merge", "combine databases (e.g. a batch's shards) into one, without duplicates");
  merge_cmd->add_option("out", merge.out, "the database to merge into (created if absent)")
      ->required();
  merge_cmd->add_option("inputs", merge.inputs, "the databases to merge in")->required();
  merge_cmd->add_flag("--quiet", merge.quiet, "no summary");

  cli::ReportArgs report;
  CLI::App* report_cmd = app.add_subcommand(
      "report", "summarise a database: each metric's mean, sd and 95 % CI per sweep point");
  report_cmd->add_option("db", report.db, "SQLite results database")->required();
  report_cmd->add_option("--run", report.run, "one run: its metrics (and its plot with --svg)");
  report_cmd->add_option("--svg", report.svg,
                         "folder for plots (with --run: the run's trajectories)");
  report_cmd->add_option("--csv", report.csv, "write the summary as CSV");
  report_cmd->add_option("--html", report.html,
                         "with --run: write a self-contained HTML replay of it");

  cli::CheckArgs check;
  CLI::App* check_cmd =
      app.add_subcommand("check", "validate scenario files; --explain prints every setting");
  check_cmd->add_option(
      "files", check.files,
      "files to check: .yaml scenarios, .interactions and .matrix (NetLogo IODA)");
  check_cmd
      ->add_option("--as", check.as,
                   "the kind of files with another extension (e.g. NetLogo's .txt)")
      ->check(CLI::IsMember({"interactions", "matrix"}));
  check_cmd->add_flag(
      "--explain", check.explain,
      "print every setting with its value and meaning (the defaults when no file is given)");

  cli::GenerateArgs generate;
  CLI::App* generate_cmd = app.add_subcommand(
      "generate", "write generated scenarios of one family, one per seed (docs/suite.md)");
  generate_cmd
      ->add_option("family", generate.family,
                   "cross, swap, pass, corridor, clutter, formation or landmark")
      ->required();
  generate_cmd->add_option("outdir", generate.outdir, "folder for the files (created if absent)")
      ->required();
  generate_cmd->add_option("--count", generate.count, "how many scenarios (seeds seed .. seed + count - 1)")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{100000}));
  generate_cmd->add_option("--seed", generate.seed, "the first seed");
  generate_cmd->add_flag("--quiet", generate.quiet, "do not list the files written");

  cli::AgentArgs agent;
  CLI::App* agent_cmd = app.add_subcommand(
      "agent", "run one robot's blocks against its body through rosbridge (docs/connector.md)");
  agent_cmd->add_option("scenario", agent.scenario, "scenario file (YAML, robocoop: 1)")->required();
  agent_cmd->add_option("--id", agent.id, "the robot this process is")->required();
  agent_cmd->add_option("--connect", agent.connect, "the rosbridge server: ws://HOST:PORT")
      ->required();
  agent_cmd->add_option("--db", agent.db,
                        "SQLite results database for this robot's rows (created, or appended to)");
  agent_cmd->add_option("--seed", agent.seed, "replace the scenario's seed");
  agent_cmd->add_option("--set", agent.sets, "override a setting: path=value (repeatable)")
      ->type_size(1)
      ->allow_extra_args(false);

  cli::ServeSimArgs serve;
  CLI::App* serve_cmd = app.add_subcommand(
      "serve-sim", "simulate a scenario's bodies in real time behind a rosbridge v2 server");
  serve_cmd->add_option("scenario", serve.scenario, "scenario file (YAML, robocoop: 1)")->required();
  serve_cmd->add_option("--listen", serve.listen,
                        "HOST:PORT to listen on (default 127.0.0.1:9090; port 0: any free one)");
  serve_cmd->add_option("--speed", serve.speed, "simulated seconds per wall-clock second")
      ->check(CLI::Range(0.01, 1000.0));
  serve_cmd->add_option("--seed", serve.seed, "replace the scenario's seed");
  serve_cmd->add_option("--set", serve.sets, "override a setting: path=value (repeatable)")
      ->type_size(1)
      ->allow_extra_args(false);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "robocoop: error: " << e.what() << "\n(run 'robocoop --help' for usage)\n";
    return 2;
  }
  // What a command did not handle still ends in a message and a status, never an abort: a path
  // that cannot be created is the user's input (2), anything else a failure (1).
  try {
    if (run_cmd->parsed()) return cli::run_command(run);
    if (check_cmd->parsed()) return cli::check_command(check);
    if (batch_cmd->parsed()) return cli::batch_command(batch);
    if (merge_cmd->parsed()) return cli::merge_command(merge);
    if (report_cmd->parsed()) return cli::report_command(report);
    if (generate_cmd->parsed()) return cli::generate_command(generate);
    if (agent_cmd->parsed()) return cli::agent_command(agent);
    if (serve_cmd->parsed()) return cli::serve_sim_command(serve);
  } catch (const std::filesystem::filesystem_error& e) {
    std::cerr << e.path1().string() << ":1:1: error: " << e.code().message() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "robocoop: error: " << e.what() << "\n";
    return 1;
  }
  return 2;
}

}  // namespace robocoop::experiments
