// Exponential back-off between reconnection attempts: initial, doubled after
// each failed attempt up to a ceiling, back to initial once a link works.
// Deterministic (no jitter) so that tests and replays see the same schedule.
#pragma once

#include <algorithm>
#include <chrono>

namespace quadtrack::mocap {

class Backoff {
 public:
  Backoff(std::chrono::milliseconds initial, std::chrono::milliseconds max)
      : initial_(std::max(initial, std::chrono::milliseconds(1))),
        max_(std::max(max, initial_)),
        next_(initial_) {}

  // The delay to wait now; the one after it is twice as long (at most max).
  std::chrono::milliseconds next() {
    const auto delay = next_;
    next_ = std::min(next_ * 2, max_);
    return delay;
  }
  void reset() { next_ = initial_; }

 private:
  std::chrono::milliseconds initial_;
  std::chrono::milliseconds max_;
  std::chrono::milliseconds next_;
};

}  // namespace quadtrack::mocap
