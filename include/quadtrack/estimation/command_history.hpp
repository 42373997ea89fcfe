// The commands sent, in a fixed ring (no allocation): what acts on the vehicle
// at time s when actuation lags the send by `delay` is the last command sent at
// or before s - delay. The estimator predicts with it, both between
// measurements and forward over the latency it compensates.
#pragma once

#include <array>
#include <cstddef>

#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::estimation {

class CommandHistory {
 public:
  // 1.28 s at 100 Hz: more than the longest latency_compensation_s (1 s) plus a tick.
  static constexpr std::size_t kCapacity = 128;

  // Times must not decrease; a command at the newest time replaces it.
  void push(double t_sent_s, const model::Control& u) {
    if (size_ > 0 && t_sent_s <= t_[newest()]) {
      u_[newest()] = u;
      return;
    }
    head_ = (head_ + 1) % kCapacity;
    t_[head_] = t_sent_s;
    u_[head_] = u;
    if (size_ < kCapacity) ++size_;
  }

  // The command in effect at t_s: the last one sent at or before it; zero
  // before the first (the drone hovers), the oldest kept if t_s is older still.
  model::Control at(double t_s) const {
    if (size_ == 0) return model::Control::Zero();
    constexpr double kEpsilon = 1e-9;  // a command sent "at" t_s counts despite rounding
    std::size_t i = head_;
    for (std::size_t n = 0; n < size_; ++n) {
      if (t_[i] <= t_s + kEpsilon) return u_[i];
      i = (i + kCapacity - 1) % kCapacity;
    }
    return size_ == kCapacity ? u_[(head_ + 1) % kCapacity] : model::Control::Zero();
  }

  void clear() { size_ = 0; }
  std::size_t size() const { return size_; }

 private:
  std::size_t newest() const { return head_; }

  std::array<double, kCapacity> t_{};
  std::array<model::Control, kCapacity> u_{};
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace quadtrack::estimation
