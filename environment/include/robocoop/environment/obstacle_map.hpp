#pragma once
// The static obstacles of the world and the walls of its bounds, indexed by a
// Boost.Geometry R-tree (of bounding boxes) for the simulator's queries.
#include <memory>
#include <span>
#include <variant>
#include <vector>

#include "robocoop/environment/world.hpp"

namespace robocoop::environment {

class ObstacleMap {
 public:
  static constexpr int kWalls = -1;  // `index` of a result that is the bounds' wall

  struct Nearest {
    double distance;  // signed distance from the point to the boundary (negative: inside)
    int index;        // obstacle index, or kWalls
  };

  ObstacleMap(const Box& bounds, std::vector<Obstacle> obstacles);
  ~ObstacleMap();
  ObstacleMap(ObstacleMap&&) noexcept;
  ObstacleMap& operator=(ObstacleMap&&) noexcept;

  const Box& bounds() const { return bounds_; }
  std::span<const Obstacle> obstacles() const { return obstacles_; }

  // The nearest boundary among the walls and the obstacles whose bounding box comes within
  // `reach` of p. Exact whenever the true nearest distance is below `reach`.
  Nearest nearest_within(const Vec2& p, double reach) const;
  // The nearest boundary, exact, however far.
  Nearest nearest(const Vec2& p) const;
  // The nearest boundary among the walls and the given obstacles.
  Nearest nearest_among(const Vec2& p, std::span<const int> candidates) const;

  // Indices of the obstacles whose bounding box intersects `query`, in index order.
  void candidates(const Box& query, std::vector<int>& out) const;
  // The shapes of the obstacles whose boundary is within `reach` of `origin` (what a range
  // sensor there reaches), in index order, to `out` (cleared first). `candidates` is left
  // holding those whose bounding box comes within `reach` (for ray casts among them).
  void shapes_within(const Vec2& origin, double reach, std::vector<int>& candidates,
                     std::vector<std::variant<Circle, Polygon>>& out) const;

  // Distance to the first obstacle or wall hit by the ray, among `candidates`; max_range when
  // nothing is hit.
  double ray_cast(const Vec2& origin, const Vec2& dir, double max_range,
                  std::span<const int> candidates) const;

 private:
  struct Index;
  Box bounds_;
  std::vector<Obstacle> obstacles_;
  std::unique_ptr<Index> index_;
};

}  // namespace robocoop::environment
