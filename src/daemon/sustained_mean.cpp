#include "quadtrack/daemon/sustained_mean.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::daemon {

void SustainedMean::restart() {
  head_ = count_ = 0;
  sum_.setZero();
  sum_reference_.setZero();
  mean_.setZero();
  above_ = false;
}

void SustainedMean::clear() {
  restart();
  latched_ = false;
  largest_ = 0;
}

Eigen::Vector2d SustainedMean::reference_mean() const {
  return count_ > 0 ? Eigen::Vector2d(sum_reference_ / static_cast<double>(count_))
                    : Eigen::Vector2d::Zero();
}

bool SustainedMean::add(double t_s, const Eigen::Vector2d& e, const Eigen::Vector2d& reference) {
  if (latched_) return true;
  if (!e.allFinite() || !reference.allFinite() || !std::isfinite(t_s)) return false;
  // Drop what left the window (and the oldest if full), then add.
  while (count_ > 0) {
    const Sample& oldest = window_[(head_ + kCapacity - count_) % kCapacity];
    if (count_ < kCapacity && t_s - oldest.t_s <= settings_.window_s) break;
    sum_ -= oldest.e;
    sum_reference_ -= oldest.reference;
    --count_;
  }
  window_[head_] = Sample{t_s, e, reference};
  head_ = (head_ + 1) % kCapacity;
  ++count_;
  sum_ += e;
  sum_reference_ += reference;
  // Judged on half a window at least (after a gap, a window's worth of samples).
  const Sample& oldest = window_[(head_ + kCapacity - count_) % kCapacity];
  if (t_s - oldest.t_s < 0.5 * settings_.window_s) return false;
  mean_ = sum_ / static_cast<double>(count_);
  const double size = mean_.norm();
  largest_ = std::max(largest_, size);
  if (!(size <= settings_.limit)) {
    if (!above_) {
      above_ = true;
      above_since_s_ = t_s;
    }
    if (t_s - above_since_s_ >= settings_.sustain_s) latched_ = true;
  } else {
    above_ = false;
  }
  return latched_;
}

}  // namespace quadtrack::daemon
