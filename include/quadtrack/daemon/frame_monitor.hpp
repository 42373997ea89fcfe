// In flight: navdata's body velocity against the mocap's velocity rotated into
// the body frame by the mocap yaw. A frame that was right can go wrong in the
// air (a marker set swapped, another object taking the tracker's name): the
// two then disagree. Their difference (the innovation), averaged over
// window_s, above velocity_max for sustain_s: a mismatch, latched until
// reset() (the flight lands). Pure: time comes in; fixed storage.
#pragma once

#include <Eigen/Core>
#include <array>

#include "quadtrack/daemon/frame_check_settings.hpp"
#include "quadtrack/daemon/sustained_mean.hpp"

namespace quadtrack::daemon {

struct MonitorInput {
  double t_s = 0;
  bool active = false;  // flying under the controller, mocap and navdata fresh
  bool new_navdata = false;
  double vx_m_s = 0, vy_m_s = 0;  // navdata, body frame (x forward, y left)
  bool has_mocap_velocity = false;
  Eigen::Vector3d mocap_velocity = Eigen::Vector3d::Zero();  // world frame
  double yaw_rad = 0;                                        // mocap yaw
};

class FrameMonitor {
 public:
  explicit FrameMonitor(const FrameCheckSettings& settings = {});

  // Returns true while a mismatch is latched.
  bool update(const MonitorInput& in);
  void reset();

  bool mismatch() const { return mean_.latched(); }
  // The averaged innovation (navdata - mocap, body frame) and its norm, m/s.
  const Eigen::Vector2d& innovation() const { return mean_.mean(); }
  double largest_m_s() const { return mean_.largest(); }  // the largest mean |innovation| seen
  const char* message() const { return message_.data(); }

 private:
  SustainedMean mean_;
  std::array<char, 320> message_{};
};

}  // namespace quadtrack::daemon
