#pragma once
// The metric summary table that `robocoop run` prints.
#include <span>
#include <string>

#include "robocoop/experiments/records.hpp"

namespace robocoop::experiments {

std::string format_metric_value(const std::string& name, double value);
// A mean over runs: as format_metric_value, except that a mean of a count keeps the fraction
// it has (1.5 goals reached, not 2).
std::string format_metric_mean(const std::string& name, double mean);
std::string summary_table(std::span<const MetricRow> metrics);

}  // namespace robocoop::experiments
