// Settings of the mocap-frame cross-checks (`supervisor.frame_check.*`): the
// ground checks before take-off, the probe right after it and the in-flight
// monitor (frame_ground_check.hpp, frame_probe.hpp, frame_monitor.hpp).
// Times are milliseconds and angles degrees in config, SI inside.
#pragma once

#include <numbers>

#include "quadtrack/daemon/frame_check_schema.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::daemon {

struct FrameCheckSettings {
  static constexpr double kRadPerDeg = std::numbers::pi / 180.0;

  // Defaults and ranges: daemon/frame_check_schema.hpp.
  static constexpr const config::Schema& k = kFrameCheckSchema;

  // Ground: refuse take-off when the mocap pose disagrees with the drone on the floor.
  bool ground = k.flag("ground");
  double floor_max_m = k.number("floor_max_m");                         // |mocap z| on the floor
  double tilt_max_rad = kRadPerDeg * k.number("tilt_max_deg");          // mocap vs navdata tilt
  double up_axis_tilt_rad = kRadPerDeg * k.number("up_axis_tilt_deg");  // an up-axis mix-up
  double still_speed_m_s = k.number("still_speed_m_s");  // "moving" above, "still" below half

  // Probe: after the take-off, climb check, then a small forward and sideways move.
  bool probe = k.flag("probe");
  double climb_tolerance_m = k.number("climb_tolerance_m");       // mocap climb vs navdata's
  double probe_command = k.number("probe_command");               // PCMD pitch / roll of each leg
  double settle_s = 1e-3 * k.number("settle_ms");                 // hover before the first leg
  double leg_s = 1e-3 * k.number("leg_ms");                       // each leg's command
  double brake_s = 1e-3 * k.number("brake_ms");                   // hover after each leg
  double min_move_m = k.number("min_move_m");                     // navdata's displacement of a leg
  double angle_max_rad = kRadPerDeg * k.number("angle_max_deg");  // direction of a leg
  double scale_max = k.number("scale_max");  // |mocap| / |navdata| displacement within [1/x, x]

  // Monitor, in flight: navdata body velocity vs mocap velocity in the body frame...
  bool monitor = k.flag("monitor");
  double window_s = 1e-3 * k.number("window_ms");          // the innovation is averaged over this
  double velocity_max_m_s = k.number("velocity_max_m_s");  // mean |innovation| above this...
  double sustain_s = 1e-3 * k.number("sustain_ms");        // ...this long: frame_mismatch
  // and navdata tilt vs the mocap orientation's, over the same window and time.
  double monitor_tilt_max_rad = kRadPerDeg * k.number("monitor_tilt_max_deg");

  // Reads `supervisor.frame_check.*`; throws config::ConfigError naming the key.
  static FrameCheckSettings from_config(const config::Config& config);
};

}  // namespace quadtrack::daemon
