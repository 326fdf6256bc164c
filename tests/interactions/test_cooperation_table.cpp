// The seed's cooperation table (eq. 4), every cell and each threshold from just below to just
// above, decided by the shipped seed-table strategy (the table read literally) through the IODA
// engine: robot I, its neighbour J (agent 1), S = f_JS - f_IS, A = f_IA(I/J) - f_IA(I/I).
#include <gtest/gtest.h>

#include "robocoop/behaviours/strategy/cooperation.hpp"
#include "strategy_fixture.hpp"

namespace robocoop::interactions::testing {
namespace {

struct Case {
  const char* name;
  double s;       // wanted S
  const char* a;  // which placement of J gives the wanted A
  double j_x;     // J's x on the line to the goal, for the "line" placements
  bool cooperate;
};

class CooperationTable : public SeedTableFixture, public ::testing::WithParamInterface<Case> {};

TEST_P(CooperationTable, DecidedThroughTheEngine) {
  const Case& c = GetParam();
  Eigen::Vector2d j;
  double a = 0.0;
  if (std::string(c.a) == "line") {
    // I at its start (0, 0), goal (8, 0): J at (x, 0) gives A = x / 8 exactly.
    j = {c.j_x, 0.0};
    a = c.j_x / 8.0;
  } else {
    // A = 0: I and J symmetric about the goal (0, 4).
    at = start = {-1.0, 0.0};
    goal = Eigen::Vector2d(0.0, 4.0);
    j = {1.0, 0.0};
  }
  const Outcome out = decide({neighbour(1, j, own_satisfaction + c.s)});
  EXPECT_EQ(out.performed("Cooperate"), c.cooperate) << c.name;
  // The table itself agrees with the engine's decision.
  EXPECT_EQ(behaviours::cooperates(c.s, a, {0.25, 0.125}), c.cooperate) << c.name;
  if (c.cooperate) {
    const agents::DecisionRecord* d = out.find("Cooperate");
    ASSERT_NE(d, nullptr);
    EXPECT_EQ(d->targets, std::vector<std::uint32_t>{1});
    EXPECT_EQ(d->policy, "BEST:satisfaction");
    ASSERT_TRUE(out.state.waypoint);
    EXPECT_DOUBLE_EQ(out.state.waypoint->x(), j.x());  // J's last known position
    EXPECT_DOUBLE_EQ(out.state.waypoint->y(), j.y());
    ASSERT_EQ(out.events.size(), 1u);
    EXPECT_EQ(out.events[0].kind, "cooperation_start");
    EXPECT_EQ(out.events[0].other, 1);
  } else {
    EXPECT_FALSE(out.state.waypoint);
    EXPECT_TRUE(out.events.empty());
  }
}

// S is exact for 0.25 + 0.25 = 0.5 and 0.25 - 0.125 = 0.125; A = x / 8 exact for x = 1.
INSTANTIATE_TEST_SUITE_P(EveryCell, CooperationTable,
                         ::testing::Values(
                             // S > 0 and A > 0: cooperate, both gains below their thresholds.
                             Case{"S>0 A>0", 0.125, "line", 0.75, true},
                             // S > 0, A <= 0: iff S > Threshold_S.
                             Case{"S just below Th_S, A=0", 0.249, "symmetric", 0, false},
                             Case{"S at Th_S, A=0", 0.25, "symmetric", 0, false},
                             Case{"S just above Th_S, A=0", 0.251, "symmetric", 0, true},
                             Case{"S just above Th_S, A<0", 0.251, "line", -1.0, true},
                             Case{"S just below Th_S, A<0", 0.249, "line", -1.0, false},
                             // S <= 0, A > 0: iff A > Threshold_A.
                             Case{"S=0, A just below Th_A", 0.0, "line", 0.99, false},
                             Case{"S=0, A at Th_A", 0.0, "line", 1.0, false},
                             Case{"S=0, A just above Th_A", 0.0, "line", 1.01, true},
                             Case{"S<0, A just above Th_A", -0.125, "line", 1.01, true},
                             Case{"S<0, A just below Th_A", -0.125, "line", 0.99, false},
                             // S <= 0, A <= 0: never.
                             Case{"S=0, A=0", 0.0, "symmetric", 0, false},
                             Case{"S<0, A<0", -0.125, "line", -1.0, false},
                             Case{"S<0, A=0", -0.125, "symmetric", 0, false},
                             Case{"S=0, A<0", 0.0, "line", -1.0, false}),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return "Case" + std::to_string(info.index);
                         });

}  // namespace
}  // namespace robocoop::interactions::testing
