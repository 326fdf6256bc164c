#pragma once
// A RunSink that hands the rows to another sink on a thread of its own, in order, so that a
// run does not wait for SQLite between steps (the recorder's cost then overlaps the
// simulation; docs/PERFORMANCE.md). drain() waits until every row is delivered and rethrows
// what the other sink threw.
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <variant>
#include <vector>

#include "robocoop/experiments/records.hpp"

namespace robocoop::experiments {

class BackgroundSink final : public RunSink {
 public:
  explicit BackgroundSink(RunSink& target);
  ~BackgroundSink() override;  // drains, swallowing errors (call drain() to see them)
  BackgroundSink(const BackgroundSink&) = delete;
  BackgroundSink& operator=(const BackgroundSink&) = delete;

  void poses(std::span<const PoseRow> rows) override {
    push(std::vector<PoseRow>(rows.begin(), rows.end()));
  }
  void events(std::span<const EventRow> rows) override {
    push(std::vector<EventRow>(rows.begin(), rows.end()));
  }
  void decisions(std::span<const DecisionRow> rows) override {
    push(std::vector<DecisionRow>(rows.begin(), rows.end()));
  }
  void drain();

 private:
  using Batch = std::variant<std::vector<PoseRow>, std::vector<EventRow>, std::vector<DecisionRow>>;
  void push(Batch batch);
  void work();

  RunSink& target_;
  std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::deque<Batch> queue_;
  bool busy_ = false;
  bool stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

}  // namespace robocoop::experiments
