// The mocap's own velocity (world frame): the least-squares slope of the
// accepted positions over the last window_s, by receive time. Independent of
// navdata (the frame checks compare the two, the geofence predicts with it).
// Fixed storage: nothing allocates.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>

namespace quadtrack::daemon {

class MocapVelocity {
 public:
  static constexpr std::size_t kCapacity = 128;

  explicit MocapVelocity(double window_s = 0.1) : window_s_(window_s) {}

  void reset() { count_ = 0; }
  // A position at t_s (seconds on any clock that does not go back).
  void add(double t_s, const Eigen::Vector3d& position);
  // Known: at least 3 positions spanning half the window, the newest within
  // max_age_s of now_s.
  bool valid(double now_s, double max_age_s) const;
  Eigen::Vector3d velocity() const;  // m/s; zero if fewer than 2 positions

 private:
  struct Sample {
    double t_s = 0;
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
  };
  const Sample& at(std::size_t back) const {  // 0: the newest
    return samples_[(head_ + kCapacity - 1 - back) % kCapacity];
  }
  // Positions within the window of the newest.
  std::size_t in_window() const;

  double window_s_;
  std::array<Sample, kCapacity> samples_{};
  std::size_t head_ = 0;  // next slot
  std::size_t count_ = 0;
};

}  // namespace quadtrack::daemon
