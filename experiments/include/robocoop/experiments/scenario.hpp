#pragma once
// A scenario as the runner uses it: every setting resolved, every default applied, every group
// expanded into robots (DESIGN.md §6). Loaded and validated by load_scenario().
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "robocoop/agents/robot_config.hpp"
#include "robocoop/behaviours/actuation/energy.hpp"
#include "robocoop/engine/program.hpp"
#include "robocoop/environment/connectors/connector_config.hpp"
#include "robocoop/environment/radio.hpp"
#include "robocoop/environment/sensors.hpp"
#include "robocoop/environment/simulator.hpp"
#include "robocoop/environment/world.hpp"
#include "robocoop/experiments/diagnostics.hpp"
#include "robocoop/experiments/settings.hpp"
#include "robocoop/interactions/strategy_params.hpp"

namespace robocoop::experiments {

enum class StopWhen { all_goals_reached, duration };

struct Timing {
  double physics_dt = 0.01;
  double control_dt = 0.02;
  double strategy_period = 0.5;
  double horizon = 2.0;
  // The rates as whole numbers of physics steps.
  std::uint64_t control_steps = 2;
  std::uint64_t strategy_steps = 50;
};

struct FamilySpec {
  std::string name;
  std::string model = "unicycle";
  agents::RobotConfig robot;
  environment::SensorConfig sensors;
  behaviours::EnergyModel energy;
  interactions::StrategyParams strategy;
  std::uint64_t scan_steps = 10;  // physics steps between range scans
  // How its robots' bodies are reached through rosbridge (`robocoop agent`, `serve-sim`).
  environment::connectors::ConnectorConfig connector;
  SourceLocation where;
};

struct AgentSpec {
  std::string id;
  std::size_t family = 0;  // index into Scenario::families
  behaviours::Pose2 pose;
  std::optional<Eigen::Vector2d> goal;
  std::optional<double> goal_heading;  // rad: the robot arrives facing it (flatness planner)
  std::optional<std::size_t> leader;  // index into Scenario::agents
  bool follow_nearest = false;        // `leader: nearest`: the local-leader rule
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  // Its own connector settings, when it has some (else its family's).
  std::optional<environment::connectors::ConnectorConfig> connector;
  std::string group;          // the group that generated it, if any
  SourceLocation where;       // its entry (a group's entry for generated robots)
  SourceLocation pose_where;  // its pose (the entry for generated robots)
  SourceLocation goal_where;  // its goal (likewise)
};

// `disturbances:` items: a bias on what a robot's body does (`kind: bias`, the default), or
// injected planner failures (`kind: planner_failure`) on one robot or, without `agent`, on all.
struct DisturbanceSpec {
  std::optional<std::size_t> agent;  // none: every robot (planner_failure only)
  environment::Disturbance disturbance;
  std::optional<agents::PlannerFault> planner_fault;
};

struct Scenario {
  std::string file;  // as given on the command line
  std::string name;
  std::uint64_t seed = 1;
  double duration = 60.0;
  StopWhen stop_when = StopWhen::all_goals_reached;
  Timing timing;
  environment::WorldSpec world;
  bool map_known = true;  // world.map: the robots know the file's obstacles (else: perceive them)
  environment::RadioConfig radio;
  std::vector<FamilySpec> families;
  std::vector<AgentSpec> agents;
  std::vector<DisturbanceSpec> disturbances;
  double record_every = 0.1;       // s, pose samples
  double transient = 5.0;          // s, metrics.transient
  std::string params_json = "{}";  // the --set overrides, as JSON (runs.params)
  // The Strategy block's program (IODA), compiled against the scenario's families, which are
  // its families in the same order; and where it came from.
  std::shared_ptr<const engine::Program> strategy;
  std::vector<std::string> strategy_files;
  std::vector<Diagnostic> warnings;  // it loads, but perhaps not as meant (printed by the CLI)
};

// How robot `agent`'s body is reached (its own connector settings, else its family's), with
// the namespace defaulting to its id.
inline environment::connectors::ConnectorConfig connector_of(const Scenario& sc, std::size_t agent) {
  const AgentSpec& a = sc.agents[agent];
  environment::connectors::ConnectorConfig c =
      a.connector ? *a.connector : sc.families[a.family].connector;
  if (c.ns.empty()) c.ns = a.id;
  return c;
}

// The ids of the world's landmarks, in world order (the bearing topics follow it).
inline std::vector<std::string> landmark_ids(const Scenario& sc) {
  std::vector<std::string> ids;
  for (const environment::Landmark& l : sc.world.landmarks) ids.push_back(l.id);
  return ids;
}

// Robot `agent`'s topics (docs/connector.md).
inline environment::connectors::RobotTopics connector_topics(const Scenario& sc, std::size_t agent) {
  const environment::connectors::ConnectorConfig c = connector_of(sc, agent);
  return environment::connectors::robot_topics(c, c.ns, landmark_ids(sc));
}

struct LoadOptions {
  std::vector<std::string> overrides;  // --set key=value
  std::optional<std::uint64_t> seed;   // --seed
  SettingsLog* log = nullptr;          // receives every setting read, for --explain
};

// Reads, validates and resolves a scenario file. Throws InputError with every problem found,
// each located in its file (or in its --set argument).
Scenario load_scenario(const std::string& file, const LoadOptions& options = {});
// Same, from text; `name` stands for the file in messages.
Scenario load_scenario_text(const std::string& text, const std::string& name,
                            const LoadOptions& options = {});

}  // namespace robocoop::experiments
