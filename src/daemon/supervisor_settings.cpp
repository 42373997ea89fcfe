#include "quadtrack/daemon/supervisor_settings.hpp"

#include <string>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::daemon {

namespace {
// A time in ms in the config, in s in the settings.
double seconds(const config::SchemaReader& r, std::string_view name_ms) {
  return 1e-3 * r.number(name_ms);
}
}  // namespace

SupervisorSettings SupervisorSettings::from_config(const config::Config& c) {
  SupervisorSettings s;
  const config::SchemaReader failsafe(c, kFailsafeSchema, "failsafe");
  s.mocap_stale_s = seconds(failsafe, "mocap_stale_ms");
  s.navdata_stale_s = seconds(failsafe, "navdata_stale_ms");
  s.mocap_grace_s = seconds(failsafe, "mocap_grace_ms");
  s.navdata_grace_s = seconds(failsafe, "navdata_grace_ms");
  s.geofence_grace_s = seconds(failsafe, "geofence_grace_ms");
  s.controller_grace_s = seconds(failsafe, "controller_grace_ms");
  s.frame_mismatch_grace_s = seconds(failsafe, "frame_mismatch_grace_ms");
  s.battery_land_pct = failsafe.number("battery_land_pct");
  const config::SchemaReader supervisor(c, kSupervisorSchema, "supervisor");
  s.battery_takeoff_pct = supervisor.number("battery_takeoff_pct");
  if (s.battery_takeoff_pct < s.battery_land_pct)
    throw config::ConfigError(supervisor.key("battery_takeoff_pct"),
                              std::to_string(s.battery_takeoff_pct) + " is below " +
                                  failsafe.key("battery_land_pct") + " (" +
                                  std::to_string(s.battery_land_pct) + ")");
  s.takeoff_timeout_s = seconds(supervisor, "takeoff_timeout_ms");
  s.land_retry_s = seconds(supervisor, "land_retry_ms");
  s.mission_start_radius_m = supervisor.number("mission_start_radius_m");
  s.mission_start_speed_m_s = supervisor.number("mission_start_speed_m_s");
  s.mission_start_timeout_s = seconds(supervisor, "mission_start_timeout_ms");
  s.mission_start_wide_radius_m = supervisor.number("mission_start_wide_radius_m");
  if (s.mission_start_wide_radius_m < s.mission_start_radius_m)
    throw config::ConfigError(supervisor.key("mission_start_wide_radius_m"),
                              std::to_string(s.mission_start_wide_radius_m) + " is below " +
                                  supervisor.key("mission_start_radius_m") + " (" +
                                  std::to_string(s.mission_start_radius_m) + ")");
  s.resume_mission = supervisor.flag("resume_mission");

  s.frame_check = FrameCheckSettings::from_config(c);

  GeofenceSettings& g = s.geofence;
  const config::SchemaReader geofence(c, kGeofenceSchema, "geofence");
  g.enabled = geofence.flag("enabled");
  g.braking_time_s = seconds(geofence, "braking_time_ms");
  const auto lo = geofence.list<3>("min_m");
  const auto hi = geofence.list<3>("max_m");
  for (int i = 0; i < 3; ++i) {
    g.min[i] = lo[i];
    g.max[i] = hi[i];
    if (!(g.max[i] > g.min[i]))
      throw config::ConfigError(geofence.key("max_m"),
                                "[" + std::to_string(i) + "] = " + std::to_string(g.max[i]) +
                                    " is not above " + geofence.key("min_m"));
  }
  return s;
}

}  // namespace quadtrack::daemon
