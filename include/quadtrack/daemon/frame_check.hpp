// The mocap-frame cross-checks of one flight loop, together: the mocap's own
// velocity, the ground check (before take-off), the probe (right after it)
// and the monitors of velocity and tilt (in flight). The flight loop runs it every tick before the
// supervisor, hands the supervisor its verdicts and, while the probe moves the
// drone, flies the probe's command instead of the controller's. No I/O, no
// clock, no allocation.
#pragma once

#include <array>

#include "quadtrack/ardrone/navdata.hpp"
#include "quadtrack/daemon/frame_check_settings.hpp"
#include "quadtrack/daemon/frame_ground_check.hpp"
#include "quadtrack/daemon/frame_monitor.hpp"
#include "quadtrack/daemon/frame_probe.hpp"
#include "quadtrack/daemon/frame_tilt_monitor.hpp"
#include "quadtrack/daemon/mocap_velocity.hpp"
#include "quadtrack/daemon/supervisor.hpp"
#include "quadtrack/mocap/tracked_pose.hpp"

namespace quadtrack::daemon {

struct FrameCheckInput {
  double t_s = 0;                                    // the tick (flight-loop seconds)
  SupervisorState state = SupervisorState::kInit;    // after the previous tick
  bool takeoff_began = false;                        // the previous tick asked for a take-off
  bool new_pose = false;                             // a pose the estimator accepted, this tick
  double pose_t_s = 0;                               // its receive time
  bool pose_fresh = false;                           // the latest accepted pose is not stale
  const mocap::TrackedPose* pose = nullptr;          // the latest accepted one (or nullptr)
  bool navdata_fresh = false;                        // with a demo block
  bool new_navdata = false;
  double navdata_t_s = 0;
  const ardrone::NavdataDemo* demo = nullptr;
  DroneState drone = DroneState::kUnknown;
  double mocap_stale_s = 0.15;
};

struct FrameCheckOutput {
  bool ground_ok = true;  // the supervisor may take off as far as the frame goes
  GroundFinding ground = GroundFinding::kUnknown;
  bool probe_done = true;  // no probe pending or running (passed, off, or not ours)
  bool probe_failed = false;
  ProbeState probe = ProbeState::kIdle;
  bool probe_command = false;  // fly `u` this tick instead of hovering
  model::Control u = model::Control::Zero();
  bool mismatch = false;  // the monitor's latched verdict
  bool has_velocity = false;
  std::array<double, 3> velocity{0, 0, 0};  // the mocap's, world frame (m/s)
  // A finding to log this tick (a probe verdict, a mismatch): the line.
  const char* event = nullptr;
};

class FrameCheck {
 public:
  explicit FrameCheck(const FrameCheckSettings& settings = {});

  void update(const FrameCheckInput& in, FrameCheckOutput& out);

  // The ground finding of the last tick as a line (what is wrong, how to fix it).
  const char* ground_message() const { return ground_message_.data(); }
  const FrameProbe& probe() const { return probe_; }
  const FrameMonitor& monitor() const { return monitor_; }
  const TiltMonitor& tilt_monitor() const { return tilt_monitor_; }
  const FrameCheckSettings& settings() const { return settings_; }

 private:
  FrameCheckSettings settings_;
  MocapVelocity velocity_;
  FrameProbe probe_;
  FrameMonitor monitor_;
  TiltMonitor tilt_monitor_;
  // The rigid body's tilt offset on the floor (mocap - navdata), averaged.
  Tilt ground_offset_;
  bool has_ground_offset_ = false;
  bool probing_flight_ = false;  // this flight's take-off was ours: it is probed
  GroundFinding last_ground_ = GroundFinding::kUnknown;
  bool mismatch_reported_ = false;
  std::array<char, 400> ground_message_{};
};

// Body-frame velocities (x forward, y left) of a navdata demo block.
inline Eigen::Vector2d navdata_body_velocity(const ardrone::NavdataDemo& demo) {
  return {demo.vx_m_s(), -demo.vy_m_s()};
}

}  // namespace quadtrack::daemon
