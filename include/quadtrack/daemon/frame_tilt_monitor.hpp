// In flight: navdata's tilt (theta, phi) against the tilt of the mocap's
// orientation, both as roll and pitch of the body. The drone's own attitude
// sensors and the rigid body see the same tilt when the rigid body's axes are
// the drone's; a forward axis off the nose swaps or flips them as soon as the
// drone leans, and another object taking the tracker's name does not lean with
// it. The rigid body's small offset measured on the floor (the ground check's
// mocap - navdata tilt) is taken off first. The difference, averaged over
// window_s, above monitor_tilt_max for sustain_s: a mismatch, latched until
// reset(). Pure: time comes in; fixed storage.
//
// Not the tilt the commanded acceleration implies: the command is computed in
// the mocap's frame and the drone leans as commanded, so that pair agrees
// under any frame error; only sensors independent of the mocap can disagree.
#pragma once

#include <array>

#include "quadtrack/daemon/frame_check_settings.hpp"
#include "quadtrack/daemon/frame_ground_check.hpp"
#include "quadtrack/daemon/sustained_mean.hpp"

namespace quadtrack::daemon {

struct TiltMonitorInput {
  double t_s = 0;
  bool active = false;  // flying under the controller, mocap and navdata fresh
  bool new_navdata = false;
  Tilt navdata;  // navdata_tilt(theta, phi)
  Tilt mocap;    // tilt_of(the pose's orientation)
  Tilt offset;   // the rigid body's offset on the floor (mocap - navdata), taken off
};

class TiltMonitor {
 public:
  explicit TiltMonitor(const FrameCheckSettings& settings = {});

  // Returns true while a mismatch is latched.
  bool update(const TiltMonitorInput& in);
  void reset();  // a new flight: no latch

  bool mismatch() const { return mean_.latched(); }
  double largest_rad() const { return mean_.largest(); }  // the largest mean difference seen
  const char* message() const { return message_.data(); }

 private:
  SustainedMean mean_;
  std::array<char, 360> message_{};
};

}  // namespace quadtrack::daemon
