#include "robocoop/experiments/background_sink.hpp"

#include <type_traits>
#include <utility>

namespace robocoop::experiments {

BackgroundSink::BackgroundSink(RunSink& target) : target_(target), thread_([this] { work(); }) {}

BackgroundSink::~BackgroundSink() {
  try {
    drain();
  } catch (...) {
  }
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
}

void BackgroundSink::push(Batch batch) {
  {
    std::lock_guard lock(mutex_);
    if (error_) return;  // the target failed: drain() reports it
    queue_.push_back(std::move(batch));
  }
  wake_.notify_one();
}

void BackgroundSink::drain() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [&] { return queue_.empty() && !busy_; });
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void BackgroundSink::work() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, and nothing left
    Batch batch = std::move(queue_.front());
    queue_.pop_front();
    busy_ = true;
    lock.unlock();
    try {
      std::visit(
          [&](const auto& rows) {
            using Row = typename std::decay_t<decltype(rows)>::value_type;
            if constexpr (std::is_same_v<Row, PoseRow>) target_.poses(rows);
            if constexpr (std::is_same_v<Row, EventRow>) target_.events(rows);
            if constexpr (std::is_same_v<Row, DecisionRow>) target_.decisions(rows);
          },
          batch);
    } catch (...) {
      lock.lock();
      error_ = std::current_exception();
      queue_.clear();
      busy_ = false;
      idle_.notify_all();
      continue;
    }
    lock.lock();
    busy_ = false;
    if (queue_.empty()) idle_.notify_all();
  }
}

}  // namespace robocoop::experiments
