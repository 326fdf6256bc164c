#pragma once
// One robot's world as its Strategy block sees it at a tick, for the IODA engine: agent 0 is
// the robot itself, agents 1..n its neighbours as their last messages describe them. Nothing
// else is known: the engine's `target:` primitives on a neighbour read what it broadcast, so
// the strategy stays decentralised.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "robocoop/agents/strategy_block.hpp"
#include "robocoop/behaviours/strategy/way_points.hpp"
#include "robocoop/engine/world.hpp"
#include "robocoop/interactions/strategy_params.hpp"

namespace robocoop::interactions {

class RobotView final : public engine::World {
 public:
  static constexpr engine::AgentId kSelf = 0;

  struct Other {
    std::uint32_t agent;  // scenario agent index
    Eigen::Vector2d position;
    double satisfaction;
    double fulfilment;
    std::int32_t leader;  // whom it follows, -1 if none
    double radius;
  };

  // Prepares the view for one tick.
  void reset(const agents::StrategyInput& in, agents::StrategyState& state,
             const StrategyParams& params, std::vector<agents::StrategyEvent>& events);

  void perceive(engine::AgentId source, std::vector<engine::Neighbour>& out) override;

  const agents::StrategyInput& in() const { return *in_; }
  agents::StrategyState& state() { return *state_; }
  const StrategyParams& params() const { return *params_; }
  std::vector<agents::StrategyEvent>& events() { return *events_; }
  const std::vector<Other>& others() const { return others_; }

  bool is_self(engine::AgentId id) const { return id == kSelf; }
  const Other& other(engine::AgentId id) const { return others_[id - 1]; }
  // Scenario agent index of a view agent.
  std::uint32_t agent_of(engine::AgentId id) const {
    return is_self(id) ? in_->self : other(id).agent;
  }
  Eigen::Vector2d position(engine::AgentId id) const;
  double satisfaction(engine::AgentId id) const;
  double fulfilment(engine::AgentId id) const;
  // The robot's fulfilment f_A evaluated at `at` (0 without a goal).
  double own_fulfilment_at(const Eigen::Vector2d& at) const;
  // What the robot knows around it, for the way points (behaviours/strategy/way_points.hpp).
  behaviours::Surroundings surroundings() const;

 private:
  const agents::StrategyInput* in_ = nullptr;
  agents::StrategyState* state_ = nullptr;
  const StrategyParams* params_ = nullptr;
  std::vector<agents::StrategyEvent>* events_ = nullptr;
  std::vector<Other> others_;
  std::vector<behaviours::Surroundings::Neighbour> around_;  // the others' discs
};

}  // namespace robocoop::interactions
