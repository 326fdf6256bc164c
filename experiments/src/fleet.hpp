#pragma once
// A scenario's robots as the runner, serve-sim and the agent build them (private to
// experiments/): their simulated bodies, and each robot's blocks with its task and strategy.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "robocoop/agents/robot.hpp"
#include "robocoop/environment/simulator.hpp"
#include "robocoop/experiments/scenario.hpp"

namespace robocoop::experiments {

// Every robot's simulated body, in agent order.
std::vector<environment::BodySpec> bodies_of(const Scenario& sc);

// The family index of every agent, shared by the robots' Strategy blocks.
std::shared_ptr<const std::vector<std::uint32_t>> families_of(const Scenario& sc);

// Robot `i`'s blocks: its task from the scenario, its Strategy block running the scenario's
// IODA program on its own engine with its own random stream.
agents::Robot make_robot(const Scenario& sc, std::size_t i, const agents::RobotTiming& timing,
                         const std::shared_ptr<const std::vector<std::uint32_t>>& family_of);

}  // namespace robocoop::experiments
