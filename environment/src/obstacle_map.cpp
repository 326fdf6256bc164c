#include "robocoop/environment/obstacle_map.hpp"

#include <algorithm>
#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <boost/iterator/function_output_iterator.hpp>
#include <limits>

namespace robocoop::environment {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using BgPoint = bg::model::point<double, 2, bg::cs::cartesian>;
using BgBox = bg::model::box<BgPoint>;
using Entry = std::pair<BgBox, int>;

struct ObstacleMap::Index {
  bgi::rtree<Entry, bgi::quadratic<16>> tree;
};

namespace {

BgBox to_bg(const Box& b) {
  return {BgPoint(b.min.x(), b.min.y()), BgPoint(b.max.x(), b.max.y())};
}

Box box_of(const Obstacle& o) {
  return std::visit([](const auto& s) { return bounding_box(s); }, o.shape);
}

}  // namespace

ObstacleMap::ObstacleMap(const Box& bounds, std::vector<Obstacle> obstacles)
    : bounds_(bounds), obstacles_(std::move(obstacles)), index_(std::make_unique<Index>()) {
  std::vector<Entry> entries;
  entries.reserve(obstacles_.size());
  for (std::size_t i = 0; i < obstacles_.size(); ++i)
    entries.emplace_back(to_bg(box_of(obstacles_[i])), static_cast<int>(i));
  index_->tree = decltype(index_->tree)(entries.begin(), entries.end());  // packed build
}

ObstacleMap::~ObstacleMap() = default;
ObstacleMap::ObstacleMap(ObstacleMap&&) noexcept = default;
ObstacleMap& ObstacleMap::operator=(ObstacleMap&&) noexcept = default;

ObstacleMap::Nearest ObstacleMap::nearest_within(const Vec2& p, double reach) const {
  Nearest best{distance_to_walls(p, bounds_), kWalls};
  const Box query{p - Vec2(reach, reach), p + Vec2(reach, reach)};
  index_->tree.query(bgi::intersects(to_bg(query)),
                     boost::make_function_output_iterator([&](const Entry& e) {
                       const double d = signed_distance(p, obstacles_[e.second]);
                       if (d < best.distance || (d == best.distance && e.second < best.index))
                         best = {d, e.second};
                     }));
  return best;
}

ObstacleMap::Nearest ObstacleMap::nearest(const Vec2& p) const {
  Nearest best{distance_to_walls(p, bounds_), kWalls};
  if (obstacles_.empty()) return best;
  const BgPoint q(p.x(), p.y());
  for (auto it = index_->tree.qbegin(bgi::nearest(q, static_cast<unsigned>(obstacles_.size())));
       it != index_->tree.qend(); ++it) {
    // Boxes come in increasing distance; a box farther than the best shape ends the search.
    // Inside a shape (best < 0) every box that contains the point is at distance 0 and must
    // still be looked at: another shape may hold the point deeper.
    if (bg::distance(q, it->first) > std::max(best.distance, 0.0)) break;

    const double d = signed_distance(p, obstacles_[it->second]);
    if (d < best.distance || (d == best.distance && it->second < best.index))
      best = {d, it->second};
  }
  return best;
}

ObstacleMap::Nearest ObstacleMap::nearest_among(const Vec2& p,
                                                std::span<const int> candidates) const {
  Nearest best{distance_to_walls(p, bounds_), kWalls};
  for (int i : candidates) {
    const double d = signed_distance(p, obstacles_[static_cast<std::size_t>(i)]);
    if (d < best.distance) best = {d, i};
  }
  return best;
}

void ObstacleMap::candidates(const Box& query, std::vector<int>& out) const {
  out.clear();
  index_->tree.query(
      bgi::intersects(to_bg(query)),
      boost::make_function_output_iterator([&](const Entry& e) { out.push_back(e.second); }));
  std::sort(out.begin(), out.end());
}

void ObstacleMap::shapes_within(const Vec2& origin, double reach, std::vector<int>& candidates,
                                std::vector<std::variant<Circle, Polygon>>& out) const {
  const Vec2 box(reach, reach);
  this->candidates({origin - box, origin + box}, candidates);
  out.clear();
  for (const int k : candidates) {
    const Obstacle& o = obstacles_[static_cast<std::size_t>(k)];
    if (signed_distance(origin, o) <= reach) out.push_back(o.shape);
  }
}

double ObstacleMap::ray_cast(const Vec2& origin, const Vec2& dir, double max_range,
                             std::span<const int> candidates) const {
  double best = ray_cast_walls(origin, dir, max_range, bounds_).value_or(max_range);
  for (int i : candidates) {
    const auto hit =
        std::visit([&](const auto& s) { return environment::ray_cast(origin, dir, best, s); },
                   obstacles_[i].shape);
    if (hit) best = std::min(best, *hit);
  }
  return best;
}

}  // namespace robocoop::environment
