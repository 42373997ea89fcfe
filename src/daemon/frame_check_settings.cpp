#include "quadtrack/daemon/frame_check_settings.hpp"

#include <numbers>
#include <string>

#include "quadtrack/config/config.hpp"

namespace quadtrack::daemon {

FrameCheckSettings FrameCheckSettings::from_config(const config::Config& c) {
  FrameCheckSettings s;
  const std::string p = "supervisor.frame_check.";
  constexpr double kDeg = FrameCheckSettings::kRadPerDeg;
  const auto ms = [&](const char* key, double value_s, double min_ms, double max_ms) {
    return 1e-3 * c.get_double(p + key, value_s * 1e3, min_ms, max_ms);
  };
  const auto deg = [&](const char* key, double value_rad, double min_deg, double max_deg) {
    return kDeg * c.get_double(p + key, value_rad / kDeg, min_deg, max_deg);
  };
  s.ground = c.get_bool(p + "ground", s.ground);
  s.floor_max_m = c.get_double(p + "floor_max_m", s.floor_max_m, 0.01, 10);
  s.tilt_max_rad = deg("tilt_max_deg", s.tilt_max_rad, 0.5, 45);
  s.up_axis_tilt_rad = deg("up_axis_tilt_deg", s.up_axis_tilt_rad, 10, 90);
  s.still_speed_m_s = c.get_double(p + "still_speed_m_s", s.still_speed_m_s, 0.01, 5);
  s.probe = c.get_bool(p + "probe", s.probe);
  s.climb_tolerance_m = c.get_double(p + "climb_tolerance_m", s.climb_tolerance_m, 0.01, 5);
  s.probe_command = c.get_double(p + "probe_command", s.probe_command, 0.02, 0.5);
  s.settle_s = ms("settle_ms", s.settle_s, 0, 5000);
  s.leg_s = ms("leg_ms", s.leg_s, 100, 3000);
  s.brake_s = ms("brake_ms", s.brake_s, 100, 5000);
  s.min_move_m = c.get_double(p + "min_move_m", s.min_move_m, 0.001, 1);
  s.angle_max_rad = deg("angle_max_deg", s.angle_max_rad, 5, 80);
  s.scale_max = c.get_double(p + "scale_max", s.scale_max, 1.1, 10);
  s.monitor = c.get_bool(p + "monitor", s.monitor);
  s.window_s = ms("window_ms", s.window_s, 50, 5000);
  s.velocity_max_m_s = c.get_double(p + "velocity_max_m_s", s.velocity_max_m_s, 0.02, 5);
  s.sustain_s = ms("sustain_ms", s.sustain_s, 0, 10000);
  return s;
}

}  // namespace quadtrack::daemon
