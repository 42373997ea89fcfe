// The in-flight monitors' one judgement: a 2-vector innovation averaged over
// the last window_s, judged once half a window is in, above `limit` for
// sustain_s in a row: a mismatch, latched until clear(). A second 2-vector
// (the reference the innovation is taken from) is averaged alongside, for the
// message. Pure: time comes in; fixed storage.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>

namespace quadtrack::daemon {

struct SustainedMeanSettings {
  double window_s = 0.3;
  double limit = 0.15;  // on the mean's norm
  double sustain_s = 0.3;
};

class SustainedMean {
 public:
  static constexpr std::size_t kCapacity = 512;  // samples in one window

  explicit SustainedMean(const SustainedMeanSettings& settings = {}) : settings_(settings) {}

  // Adds the sample at `t_s` (non-finite ones are skipped); true once latched.
  bool add(double t_s, const Eigen::Vector2d& innovation, const Eigen::Vector2d& reference);
  // A gap (the monitor inactive): the next window starts afresh; a latch stays.
  void restart();
  // Also forgets a latch and the largest mean (a new flight).
  void clear();

  bool latched() const { return latched_; }
  const Eigen::Vector2d& mean() const { return mean_; }
  Eigen::Vector2d reference_mean() const;
  double largest() const { return largest_; }  // the largest mean norm judged
  double above_for_s(double t_s) const { return above_ ? t_s - above_since_s_ : 0.0; }
  const SustainedMeanSettings& settings() const { return settings_; }

 private:
  struct Sample {
    double t_s = 0;
    Eigen::Vector2d e = Eigen::Vector2d::Zero();
    Eigen::Vector2d reference = Eigen::Vector2d::Zero();
  };

  SustainedMeanSettings settings_;
  std::array<Sample, kCapacity> window_{};
  std::size_t head_ = 0, count_ = 0;
  Eigen::Vector2d sum_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d sum_reference_ = Eigen::Vector2d::Zero();
  Eigen::Vector2d mean_ = Eigen::Vector2d::Zero();
  bool above_ = false;
  double above_since_s_ = 0;
  bool latched_ = false;
  double largest_ = 0;
};

}  // namespace quadtrack::daemon
