#include <gtest/gtest.h>

#include <vector>

#include "robocoop/behaviours/communication/neighbour_table.hpp"

namespace robocoop::behaviours {
namespace {

TEST(NeighbourTable, KeepsTheNewestStatePerNeighbour) {
  NeighbourTable t;
  t.receive({3, -1, 1.0, {1, 0, 0}, {}, 0.2});
  t.receive({3, -1, 0.5, {9, 9, 0}, {}, 0.2});  // older: ignored
  t.receive({4, 3, 0.7, {2, 0, 0}, {}, 0.2});
  ASSERT_EQ(t.all().size(), 2u);
  ASSERT_NE(t.find(3), nullptr);
  EXPECT_DOUBLE_EQ(t.find(3)->pose.x, 1.0);
  t.receive({3, -1, 1.1, {1.5, 0, 0}, {}, 0.2});
  EXPECT_DOUBLE_EQ(t.find(3)->pose.x, 1.5);
  EXPECT_EQ(t.find(4)->leader, 3);
  EXPECT_EQ(t.find(5), nullptr);
}

TEST(NeighbourTable, ExpiresSilentNeighboursInOrder) {
  NeighbourTable t;
  t.receive({1, -1, 0.0, {}, {}, 0.2});
  t.receive({2, -1, 0.9, {}, {}, 0.2});
  t.receive({3, -1, 0.1, {}, {}, 0.2});
  std::vector<std::uint32_t> lost;
  t.expire(1.0, 0.5, [&](const NeighbourState& n) { lost.push_back(n.id); });
  EXPECT_EQ(lost, (std::vector<std::uint32_t>{1, 3}));  // in id order
  ASSERT_EQ(t.all().size(), 1u);
  EXPECT_EQ(t.all()[0].id, 2u);
}

}  // namespace
}  // namespace robocoop::behaviours
