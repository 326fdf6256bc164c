#pragma once
// `--svg`: the run drawn as the seed's Fig. 2 - trajectories among the obstacles and landmarks,
// robot footprints with headings at regular times, formation lines from leaders to followers -
// and below it as the seed's Fig. 3: each robot's tracking error (distance to the reference point
// it tracks) and each follower's formation error (distance to its slot) against time.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "robocoop/environment/world.hpp"
#include "robocoop/experiments/records.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace robocoop::experiments {

struct PlotAgent {
  std::string id;
  double radius = 0.2;
  std::optional<Eigen::Vector2d> goal;
  std::optional<std::size_t> leader;
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();  // a follower's slot in its leader's frame, m
};

// `poses` are the run's samples (any order; agent indexes into `agents`). The error panel has a
// tracking chart if some sample has a reference (x_ref, y_ref), a formation chart if some follower
// and its leader have samples at the same times; without either, the map alone.
// The scenario's robots as the plot draws them.
std::vector<PlotAgent> plot_agents(const Scenario& sc);

std::string trajectory_svg(const std::string& title, const environment::WorldSpec& world,
                           std::span<const PlotAgent> agents, std::span<const PoseRow> poses);

}  // namespace robocoop::experiments
