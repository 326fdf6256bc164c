// The recorder's background thread: every row delivered, in order; the target's failure
// reported by drain(), never lost and never a crash.
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "robocoop/experiments/background_sink.hpp"

namespace robocoop::experiments {
namespace {

struct Recorder final : RunSink {
  std::vector<double> order;  // t of each row, poses as t, events as -t, decisions as 1000 + t
  int fail_after = -1;        // throw on the n-th batch
  int batches = 0;
  void poses(std::span<const PoseRow> r) override {
    check();
    for (const PoseRow& p : r) order.push_back(p.t);
  }
  void events(std::span<const EventRow> r) override {
    check();
    for (const EventRow& e : r) order.push_back(-e.t);
  }
  void decisions(std::span<const DecisionRow> r) override {
    check();
    for (const DecisionRow& d : r) order.push_back(1000.0 + d.t);
  }
  void check() {
    if (batches++ == fail_after) throw std::runtime_error("disk full");
  }
};

TEST(BackgroundSink, DeliversEveryRowInOrder) {
  Recorder target;
  std::vector<double> expected;
  {
    BackgroundSink sink(target);
    for (int k = 1; k <= 300; ++k) {
      std::vector<PoseRow> poses(3);
      for (int i = 0; i < 3; ++i) poses[static_cast<std::size_t>(i)].t = k + 0.1 * i;
      sink.poses(poses);
      for (const PoseRow& p : poses) expected.push_back(p.t);
      if (k % 7 == 0) {
        const EventRow e{static_cast<double>(k), 0, "goal_reached", ""};
        sink.events(std::span<const EventRow>(&e, 1));
        expected.push_back(-k);
      }
      if (k % 11 == 0) {
        DecisionRow d;
        d.t = k;
        sink.decisions(std::span<const DecisionRow>(&d, 1));
        expected.push_back(1000.0 + k);
      }
    }
    sink.drain();
    EXPECT_EQ(target.order, expected);
  }
  EXPECT_EQ(target.order, expected);
}

TEST(BackgroundSink, TheTargetsFailureIsReportedByDrain) {
  Recorder target;
  target.fail_after = 2;
  BackgroundSink sink(target);
  std::vector<PoseRow> rows(1);
  for (int k = 0; k < 10; ++k) sink.poses(rows);
  EXPECT_THROW(sink.drain(), std::runtime_error);
  EXPECT_NO_THROW(sink.drain());  // reported once
  EXPECT_EQ(target.order.size(), 2u);
}

TEST(BackgroundSink, DestroyedWithRowsPendingDeliversThem) {
  Recorder target;
  {
    BackgroundSink sink(target);
    std::vector<PoseRow> rows(50);
    for (int k = 0; k < 20; ++k) sink.poses(rows);
  }
  EXPECT_EQ(target.order.size(), 1000u);
}

}  // namespace
}  // namespace robocoop::experiments
