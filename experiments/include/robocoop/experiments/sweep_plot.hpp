#pragma once
// `robocoop report --svg DIR`: for each experiment and each parameter it sweeps over numbers,
// one SVG with a panel per metric — the metric's mean over the seeds against the parameter,
// with its 95 % confidence interval as error bars, one line per combination of the other
// swept parameters.
#include <string>
#include <vector>

#include "robocoop/experiments/report.hpp"

namespace robocoop::experiments {

// The parameters of these sweep points (one experiment's) that take two or more numeric values.
std::vector<std::string> swept_numeric_parameters(const std::vector<SweepPoint>& points);

std::string sweep_svg(const std::string& title, const std::vector<SweepPoint>& points,
                      const std::string& parameter);

}  // namespace robocoop::experiments
