#pragma once
// `robocoop report` on the runs of generated scenarios (a `generate:` plan, docs/suite.md): one
// row per scenario family — what a robotics user asks of a stack on scenarios nobody tuned.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace robocoop::experiments {

struct FamilyRow {
  std::string family;                       // "all" for the total
  std::size_t runs = 0;                     // done
  std::size_t not_done = 0;                 // failed, or never finished
  std::size_t robot_collision_runs = 0;     // runs with collisions_robot > 0
  std::size_t obstacle_collision_runs = 0;  // collisions_obstacle > 0
  std::size_t complete_runs = 0;            // every goal reached (makespan_s recorded)
  // makespan_s / makespan_lower_bound_s over the complete runs.
  std::optional<double> ratio_p50, ratio_p90;
  double planner_solves = 0.0, planner_failures = 0.0;
  // The largest of the runs' planner_ms_p99: a bound on the p99 over all their solves (each run
  // has at most 1 % of its solves above its own p99).
  std::optional<double> planner_p99_max_ms;
  double safety_interventions = 0.0;  // summed over the runs that have the metric
  std::size_t filtered_runs = 0;      // runs with a safety filter (that have the metric)
};

struct SuiteTable {
  std::int64_t experiment = 0;
  std::string experiment_name;
  std::string params;               // the sweep point without the scenario ({} without a sweep)
  std::vector<FamilyRow> families;  // in the order the plan ran them, then "all"
};

// The suite tables of every experiment in the database that ran generated scenarios (runs.params
// naming a "scenario"), one per sweep point; none when it has no such runs.
std::vector<SuiteTable> summarise_suite(const std::string& db_path);

std::string suite_table(const std::vector<SuiteTable>& tables);

}  // namespace robocoop::experiments
