#pragma once
// What a robot knows of its neighbours: only what it received from them (DESIGN.md §5).
#include <cstdint>
#include <span>
#include <vector>

#include "robocoop/behaviours/pose.hpp"

namespace robocoop::behaviours {

struct NeighbourState {
  std::uint32_t id = 0;      // the sender's agent index in the scenario
  std::int32_t leader = -1;  // whom the neighbour follows, -1 if none
  double stamp = 0.0;        // s, when the sender was in this state
  Pose2 pose;
  Twist twist;
  double radius = 0.0;
  double satisfaction = 1.0;  // its f_S, as it said
  double fulfilment = 0.0;    // its f_A, as it said
};

class NeighbourTable {
 public:
  // Keeps the newest state per neighbour; an older or equal stamp is ignored.
  void receive(const NeighbourState& state);

  // Forgets the neighbours heard from last more than `timeout` before `now`; calls
  // on_lost(state), with the last state heard, for each, in increasing id order.
  template <typename OnLost>
  void expire(double now, double timeout, OnLost&& on_lost) {
    // Called every control period: nothing is moved unless something expires.
    std::size_t i = 0;
    while (i < entries_.size() && now - entries_[i].stamp <= timeout) ++i;
    std::size_t kept = i;
    for (; i < entries_.size(); ++i) {
      if (now - entries_[i].stamp > timeout) {
        on_lost(static_cast<const NeighbourState&>(entries_[i]));
      } else {
        entries_[kept++] = entries_[i];
      }
    }
    entries_.resize(kept);
  }

  const NeighbourState* find(std::uint32_t id) const;
  // In increasing id order.
  std::span<const NeighbourState> all() const { return entries_; }

 private:
  std::vector<NeighbourState> entries_;  // sorted by id
};

}  // namespace robocoop::behaviours
