// Settings of the mocap-frame cross-checks (`supervisor.frame_check.*`): the
// ground checks before take-off, the probe right after it and the in-flight
// monitor (frame_ground_check.hpp, frame_probe.hpp, frame_monitor.hpp).
// Times are milliseconds and angles degrees in config, SI inside.
#pragma once

#include <numbers>

namespace quadtrack::config {
class Config;
}

namespace quadtrack::daemon {

struct FrameCheckSettings {
  static constexpr double kRadPerDeg = std::numbers::pi / 180.0;

  // Ground: refuse take-off when the mocap pose disagrees with the drone on the floor.
  bool ground = true;
  double floor_max_m = 0.2;        // |mocap z| on the floor at most this
  double tilt_max_rad = 5 * kRadPerDeg;       // mocap roll / pitch vs navdata's
  double up_axis_tilt_rad = 60 * kRadPerDeg;  // a tilt beyond this: an up-axis mix-up
  double still_speed_m_s = 0.1;    // "moving" above this, "still" below half of it

  // Probe: after the take-off, climb check, then a small forward and sideways move.
  bool probe = true;
  double climb_tolerance_m = 0.2;  // mocap climb vs navdata's altitude change
  double probe_command = 0.15;     // normalised PCMD pitch / roll of each leg
  double settle_s = 0.3;           // hover before the first leg
  double leg_s = 0.8;              // each leg's command
  double brake_s = 0.8;            // hover after each leg (the drone stops)
  double min_move_m = 0.02;        // navdata's displacement of a leg at least this
  double angle_max_rad = 30 * kRadPerDeg;  // mocap vs navdata direction of a leg
  double scale_max = 2.0;          // |mocap| / |navdata| displacement within [1/x, x]

  // Monitor: navdata body velocity vs mocap velocity in the body frame, in flight.
  bool monitor = true;
  double window_s = 0.3;           // the innovation is averaged over this
  double velocity_max_m_s = 0.15;  // mean |innovation| above this...
  double sustain_s = 0.3;          // ...this long: frame_mismatch

  // Reads `supervisor.frame_check.*`; throws config::ConfigError naming the key.
  static FrameCheckSettings from_config(const config::Config& config);
};

}  // namespace quadtrack::daemon
