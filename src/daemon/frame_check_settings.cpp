#include "quadtrack/daemon/frame_check_settings.hpp"

#include <string>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::daemon {

FrameCheckSettings FrameCheckSettings::from_config(const config::Config& c) {
  const config::SchemaReader r(c, kFrameCheckSchema, "supervisor.frame_check");
  const auto ms = [&](const char* name) { return 1e-3 * r.number(name); };
  const auto deg = [&](const char* name) { return kRadPerDeg * r.number(name); };
  FrameCheckSettings s;
  s.ground = r.flag("ground");
  s.floor_max_m = r.number("floor_max_m");
  s.tilt_max_rad = deg("tilt_max_deg");
  s.up_axis_tilt_rad = deg("up_axis_tilt_deg");
  s.still_speed_m_s = r.number("still_speed_m_s");
  s.probe = r.flag("probe");
  s.climb_tolerance_m = r.number("climb_tolerance_m");
  s.probe_command = r.number("probe_command");
  s.settle_s = ms("settle_ms");
  s.leg_s = ms("leg_ms");
  s.brake_s = ms("brake_ms");
  s.min_move_m = r.number("min_move_m");
  s.angle_max_rad = deg("angle_max_deg");
  s.scale_max = r.number("scale_max");
  s.monitor = r.flag("monitor");
  s.window_s = ms("window_ms");
  s.velocity_max_m_s = r.number("velocity_max_m_s");
  s.sustain_s = ms("sustain_ms");
  s.monitor_tilt_max_rad = deg("monitor_tilt_max_deg");
  return s;
}

}  // namespace quadtrack::daemon
