#include "robocoop/interactions/robot_view.hpp"

#include "robocoop/behaviours/strategy/fulfilment.hpp"

namespace robocoop::interactions {

void RobotView::reset(const agents::StrategyInput& in, agents::StrategyState& state,
                      const StrategyParams& params, std::vector<agents::StrategyEvent>& events) {
  in_ = &in;
  state_ = &state;
  params_ = &params;
  events_ = &events;
  others_.clear();
  around_.clear();
  for (const behaviours::NeighbourState& n : in.neighbours) {
    others_.push_back({n.id, {n.pose.x, n.pose.y}, n.satisfaction, n.fulfilment, n.leader, n.radius});
    around_.push_back({{n.pose.x, n.pose.y}, n.radius});
  }
}

void RobotView::perceive(engine::AgentId source, std::vector<engine::Neighbour>& out) {
  // Only the robot perceives (its neighbours are what it heard of, and act on their own);
  // distances from its own pose estimate.
  if (!is_self(source)) return;
  const Eigen::Vector2d here = position(kSelf);
  for (std::size_t k = 0; k < others_.size(); ++k)
    out.push_back({static_cast<engine::AgentId>(k + 1), (others_[k].position - here).norm()});
}

Eigen::Vector2d RobotView::position(engine::AgentId id) const {
  if (is_self(id)) return {in_->estimate.x, in_->estimate.y};
  return other(id).position;
}

double RobotView::satisfaction(engine::AgentId id) const {
  return is_self(id) ? state_->satisfaction : other(id).satisfaction;
}

double RobotView::fulfilment(engine::AgentId id) const {
  return is_self(id) ? state_->fulfilment : other(id).fulfilment;
}

behaviours::Surroundings RobotView::surroundings() const {
  behaviours::Surroundings s;
  s.pose = in_->estimate;
  s.radius = in_->radius;
  s.ranges = in_->ranges;
  s.angle_min = in_->scan_angle_min;
  s.angle_increment = in_->scan_angle_increment;
  s.range_max = in_->range_max;
  s.neighbours = around_;
  return s;
}

double RobotView::own_fulfilment_at(const Eigen::Vector2d& at) const {
  if (!in_->goal) return 0.0;
  return behaviours::fulfilment(at, in_->start, *in_->goal);
}

}  // namespace robocoop::interactions
