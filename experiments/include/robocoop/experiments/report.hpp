#pragma once
// `robocoop report`: what a database's runs say, per sweep point — the mean, standard
// deviation and 95 % confidence interval of each metric over the seeds (Student's t), as a
// table and as CSV. docs/batch.md.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "robocoop/experiments/database.hpp"

namespace robocoop::experiments {

// The 0.975 quantile of Student's t with `df` degrees of freedom (df >= 1): tabulated to 30,
// then the Cornish-Fisher expansion about the normal quantile.
double t_quantile_975(std::size_t df);

struct MetricSummary {
  std::string name;
  std::size_t n = 0;  // runs that have the metric
  double mean = 0.0;
  double sd = 0.0;    // sample standard deviation (n - 1); 0 for one run
  double ci95 = 0.0;  // half-width: t(0.975, n - 1) sd / sqrt(n); 0 for one run
};
MetricSummary summarise_metric(const std::string& name, std::span<const double> values);

struct SweepPoint {
  std::int64_t experiment = 0;
  std::string experiment_name;
  std::string params;                  // runs.params: the sweep point ({} for a lone run)
  std::size_t done = 0;                // runs summarised
  std::size_t failed = 0;              // runs not done (failed, or never finished)
  std::vector<MetricSummary> metrics;  // in DESIGN.md §8's order, then any other by name
};

// Every sweep point of every experiment in the database, in experiment then first-run order.
std::vector<SweepPoint> summarise_database(const std::string& db_path);

std::string report_table(const std::vector<SweepPoint>& points);
// One row per (experiment, sweep point, metric): experiment, name, params, metric, n, mean,
// sd, ci95_low, ci95_high.
std::string report_csv(const std::vector<SweepPoint>& points);

}  // namespace robocoop::experiments
