// Settings of the flight supervisor: the failsafe thresholds (`failsafe.*`),
// the take-off and mission rules (`supervisor.*`) and the geofence box
// (`geofence.*`). Times are milliseconds in config, seconds inside.
#pragma once

#include <array>

#include "quadtrack/daemon/frame_check_settings.hpp"
#include "quadtrack/daemon/supervisor_schema.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::daemon {

// An axis-aligned box in the world frame (m).
struct GeofenceSettings {
  // Defaults and ranges: daemon/supervisor_schema.hpp.
  bool enabled = kGeofenceSchema.flag("enabled");
  std::array<double, 3> min = kGeofenceSchema.list<3>("min_m");
  std::array<double, 3> max = kGeofenceSchema.list<3>("max_m");
  // The fence acts on where the drone would stop: position + velocity x this
  // (a drone at 3 m/s is 1 m past a fence that only sees its position).
  double braking_time_s = 1e-3 * kGeofenceSchema.number("braking_time_ms");

  bool contains(const std::array<double, 3>& p) const {
    for (int i = 0; i < 3; ++i)
      if (!(p[i] >= min[i] && p[i] <= max[i])) return false;  // NaN is outside
    return true;
  }
  // The position and, with a velocity, where braking from it ends, both inside.
  bool contains_predicted(const std::array<double, 3>& p, bool has_velocity,
                          const std::array<double, 3>& v) const {
    if (!contains(p)) return false;
    if (!has_velocity) return true;
    std::array<double, 3> ahead{};
    for (int i = 0; i < 3; ++i) ahead[i] = p[i] + v[i] * braking_time_s;
    return contains(ahead);
  }
};

struct SupervisorSettings {
  // Defaults and ranges: daemon/supervisor_schema.hpp.
  // Health thresholds: older than this is stale.
  double mocap_stale_s = 1e-3 * kFailsafeSchema.number("mocap_stale_ms");
  double navdata_stale_s = 1e-3 * kFailsafeSchema.number("navdata_stale_ms");
  // How long a fault may last while hovering before the supervisor lands.
  double mocap_grace_s = 1e-3 * kFailsafeSchema.number("mocap_grace_ms");
  double navdata_grace_s = 1e-3 * kFailsafeSchema.number("navdata_grace_ms");
  double geofence_grace_s = 1e-3 * kFailsafeSchema.number("geofence_grace_ms");
  double controller_grace_s = 1e-3 * kFailsafeSchema.number("controller_grace_ms");
  double frame_mismatch_grace_s = 1e-3 * kFailsafeSchema.number("frame_mismatch_grace_ms");
  // Battery: below land_pct in flight it lands; below takeoff_pct no take-off.
  double battery_land_pct = kFailsafeSchema.number("battery_land_pct");
  double battery_takeoff_pct = kSupervisorSchema.number("battery_takeoff_pct");
  // Take-off: airborne within this, else back to landed (and a land request).
  double takeoff_timeout_s = 1e-3 * kSupervisorSchema.number("takeoff_timeout_ms");
  // Landing: the land request is repeated this often while still airborne.
  double land_retry_s = 1e-3 * kSupervisorSchema.number("land_retry_ms");
  // A mission (autostart or operator) begins once the drone is within this
  // distance of the mission's start point; until then it holds there.
  double mission_start_radius_m = kSupervisorSchema.number("mission_start_radius_m");
  // ... and moves slower than this (navdata's speed): a drone still climbing
  // to the start point would overshoot it with the mission already running.
  double mission_start_speed_m_s = kSupervisorSchema.number("mission_start_speed_m_s");
  // Not there within mission_start_timeout_s of setting out for it (a steady
  // wind the position loop cannot cancel: it would hold short of the point for
  // ever): within mission_start_wide_radius_m the mission starts from where the
  // drone is (the tracking error it begins with is bounded by that radius);
  // farther off the approach is abandoned and reported: an operator's flight
  // holds at the start point, an autostart flight (nobody watching) lands.
  double mission_start_timeout_s = 1e-3 * kSupervisorSchema.number("mission_start_timeout_ms");
  double mission_start_wide_radius_m = kSupervisorSchema.number("mission_start_wide_radius_m");
  // A fault that clears within its grace period during a mission: true resumes
  // the mission (its clock kept running, so the reference has moved on); false
  // holds where the drone is (an autostart flight lands instead).
  bool resume_mission = kSupervisorSchema.flag("resume_mission");
  GeofenceSettings geofence;
  FrameCheckSettings frame_check;  // supervisor.frame_check.*

  // Reads `failsafe.*`, `supervisor.*` and `geofence.*`; throws
  // config::ConfigError naming the key, value and limit.
  static SupervisorSettings from_config(const config::Config& config);
};

}  // namespace quadtrack::daemon
