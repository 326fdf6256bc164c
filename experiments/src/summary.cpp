#include "robocoop/experiments/summary.hpp"

#include <cmath>
#include <cstdio>

namespace robocoop::experiments {

namespace {

bool is_count(const std::string& name) {
  return name == "goals_reached" || name == "robots" || name == "collisions_robot" ||
         name == "collisions_obstacle" || name == "comm_breaks" || name == "planner_solves" ||
         name == "planner_failures" || name == "cooperations" || name == "safety_interventions" ||
         name == "deadlocks" || name == "followers_settled";
}

}  // namespace

std::string format_metric_value(const std::string& name, double value) {
  char buf[64];
  if (is_count(name)) {
    std::snprintf(buf, sizeof buf, "%.0f", value);
  } else if (name == "realtime_factor") {
    std::snprintf(buf, sizeof buf, "%.1f", value);
  } else if (name.size() > 2 && name.compare(name.size() - 2, 2, "_m") == 0) {
    std::snprintf(buf, sizeof buf, "%.4f", value);
  } else {
    std::snprintf(buf, sizeof buf, "%.3f", value);
  }
  return buf;
}

std::string format_metric_mean(const std::string& name, double mean) {
  if (!is_count(name) || mean == std::round(mean)) return format_metric_value(name, mean);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", mean);
  return buf;
}

std::string summary_table(std::span<const MetricRow> metrics) {
  std::string out = "  metric                 value\n";
  for (const MetricRow& m : metrics) {
    char line[128];
    std::snprintf(line, sizeof line, "  %-22s %s\n", m.name.c_str(),
                  format_metric_value(m.name, m.value).c_str());
    out += line;
  }
  return out;
}

}  // namespace robocoop::experiments
