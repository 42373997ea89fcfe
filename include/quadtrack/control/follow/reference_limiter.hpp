// A reference that chases a desired point with bounded speed and acceleration,
// so that whatever the desired point does (a target that jumps 2 m in one
// frame, a target that comes back far away) the reference the NMPC sees moves
// no faster than max_speed_mps and accelerates no harder than max_accel_mps2.
//
// Each step: the commanded velocity is the desired point's velocity plus a
// correction toward it, gain * distance but at most sqrt(2 a d) (the speed
// from which it can still stop within the distance d at acceleration a); that
// is clamped to max_speed, and the velocity moves toward it by at most
// max_accel dt. On a smoothly moving target inside the limits the correction
// is zero and the reference is the desired point. Given a box (the fence), the
// velocity toward each of its walls is also bounded by the speed that can
// still stop before the wall, so the reference brakes to a halt at the fence
// instead of being stopped by it. Allocates nothing.
#pragma once

#include <Eigen/Core>

#include "quadtrack/control/follow/fence_box.hpp"
#include "quadtrack/control/follow/follow_schema.hpp"

namespace quadtrack::control {

struct LimiterSettings {
  double max_speed_mps = kFollowSchema.number("max_speed_mps");
  double max_accel_mps2 = kFollowSchema.number("max_accel_mps2");
  // 1/s: how fast a gap to the desired point closes
  double gain_per_s = kFollowSchema.number("gain_per_s");
};

struct LimiterStep {
  bool speed_limited = false;  // the commanded velocity was clamped to max_speed
  bool accel_limited = false;  // the velocity change was clamped to max_accel dt
};

class ReferenceLimiter {
 public:
  explicit ReferenceLimiter(const LimiterSettings& settings = {}) : settings_(settings) {}

  // Starts at p with velocity v (clamped to max_speed).
  void reset(const Eigen::Vector3d& p, const Eigen::Vector3d& v);
  // Advances by dt toward the desired point p_des moving at v_des, braking
  // for the walls of `box` (if given).
  LimiterStep step(const Eigen::Vector3d& p_des, const Eigen::Vector3d& v_des, double dt,
                   const FenceBox* box = nullptr);
  // The box clamp of the caller (fence): sets the state it moved to.
  void set(const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
    p_ = p;
    v_ = v;
  }

  const Eigen::Vector3d& position() const { return p_; }
  const Eigen::Vector3d& velocity() const { return v_; }
  const LimiterSettings& settings() const { return settings_; }

 private:
  LimiterSettings settings_;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
};

}  // namespace quadtrack::control
