// The followed target's motion: a Kalman filter on a constant-velocity model,
// one per axis (x, y, z and the unwrapped yaw), corrected by each mocap pose
// of the target. Its velocity is what nobody knows in advance; the filter
// estimates it from all poses together instead of differencing two noisy ones.
// A pose far from the prediction (a mocap glitch, a swapped marker set) or
// after a long gap restarts the filter there with zero velocity, so a jump is
// never read as a huge velocity. Fixed-size matrices only: nothing allocates.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "quadtrack/control/follow/follow_schema.hpp"
#include "quadtrack/control/reference/reference.hpp"

namespace quadtrack::control {

struct TargetFilterSettings {
  // mocap position noise (std. dev.)
  double position_noise_m = kFollowSchema.number("filter.position_noise_m");
  // mocap yaw noise (std. dev.)
  double yaw_noise_rad = kFollowSchema.number("filter.yaw_noise_rad");
  // White-noise densities of the unmodelled acceleration: how fast the target
  // may change its velocity (larger: a quicker, noisier velocity estimate).
  double accel_noise = kFollowSchema.number("filter.accel_noise");          // m/s^2/sqrt(Hz)
  double yaw_accel_noise = kFollowSchema.number("filter.yaw_accel_noise");  // rad/s^2/sqrt(Hz)
  double initial_velocity_std_mps = 0.5;  // at a (re)start; the yaw rate's is this in rad/s
  // a position innovation larger than this restarts the filter there
  double reset_jump_m = kFollowSchema.number("filter.reset_jump_m");
  // so does a pose this long after the previous one
  double reset_gap_s = kFollowSchema.number("filter.reset_gap_s");
};

enum class TargetFilterResult : std::uint8_t {
  kCorrected,      // a correction of the running filter
  kStarted,        // the first pose: the filter starts there
  kRestartedJump,  // the pose was more than reset_jump_m off the prediction
  kRestartedGap,   // the pose came more than reset_gap_s after the previous one
  kIgnored,        // not after the previous pose (duplicate, out of order) or not finite
};
const char* to_string(TargetFilterResult result);

class TargetFilter {
 public:
  explicit TargetFilter(const TargetFilterSettings& settings = {});

  TargetFilterResult observe(const TargetObservation& observation);
  void reset() { initialized_ = false; }

  bool initialized() const { return initialized_; }
  double time() const { return t_; }  // of the last pose used
  // The pose extrapolated at constant velocity to t_s (yaw unwrapped).
  Target pose_at(double t_s) const;
  Target velocity() const;  // [vx, vy, vz, yaw rate]
  double speed_mps() const { return velocity().head<3>().norm(); }
  const TargetFilterSettings& settings() const { return settings_; }

 private:
  struct Axis {
    Eigen::Vector2d x = Eigen::Vector2d::Zero();  // value, rate
    Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
  };
  void start(const TargetObservation& observation);
  void predict(Axis& axis, double dt, double q) const;
  void correct(Axis& axis, double z, double r) const;

  TargetFilterSettings settings_;
  bool initialized_ = false;
  double t_ = 0;
  std::array<Axis, 4> axes_{};
};

}  // namespace quadtrack::control
