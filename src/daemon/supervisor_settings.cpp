#include "quadtrack/daemon/supervisor_settings.hpp"

#include <string>

#include "quadtrack/config/config.hpp"

namespace quadtrack::daemon {

namespace {
double ms(const config::Config& c, const std::string& key, double default_s, double min_ms,
          double max_ms) {
  return 1e-3 * c.get_double(key, default_s * 1e3, min_ms, max_ms);
}
}  // namespace

SupervisorSettings SupervisorSettings::from_config(const config::Config& c) {
  SupervisorSettings s;
  s.mocap_stale_s = ms(c, "failsafe.mocap_stale_ms", s.mocap_stale_s, 1, 10000);
  s.navdata_stale_s = ms(c, "failsafe.navdata_stale_ms", s.navdata_stale_s, 1, 60000);
  s.mocap_grace_s = ms(c, "failsafe.mocap_grace_ms", s.mocap_grace_s, 0, 60000);
  s.navdata_grace_s = ms(c, "failsafe.navdata_grace_ms", s.navdata_grace_s, 0, 60000);
  s.geofence_grace_s = ms(c, "failsafe.geofence_grace_ms", s.geofence_grace_s, 0, 60000);
  s.controller_grace_s = ms(c, "failsafe.controller_grace_ms", s.controller_grace_s, 0, 60000);
  s.frame_mismatch_grace_s =
      ms(c, "failsafe.frame_mismatch_grace_ms", s.frame_mismatch_grace_s, 0, 60000);
  s.battery_land_pct = c.get_double("failsafe.battery_land_pct", s.battery_land_pct, 0, 100);
  s.battery_takeoff_pct =
      c.get_double("supervisor.battery_takeoff_pct", s.battery_takeoff_pct, 0, 100);
  if (s.battery_takeoff_pct < s.battery_land_pct)
    throw config::ConfigError("supervisor.battery_takeoff_pct",
                              std::to_string(s.battery_takeoff_pct) +
                                  " is below failsafe.battery_land_pct (" +
                                  std::to_string(s.battery_land_pct) + ")");
  s.takeoff_timeout_s = ms(c, "supervisor.takeoff_timeout_ms", s.takeoff_timeout_s, 100, 120000);
  s.land_retry_s = ms(c, "supervisor.land_retry_ms", s.land_retry_s, 100, 120000);
  s.mission_start_radius_m =
      c.get_double("supervisor.mission_start_radius_m", s.mission_start_radius_m, 0.01, 100);
  s.mission_start_speed_m_s =
      c.get_double("supervisor.mission_start_speed_m_s", s.mission_start_speed_m_s, 0.01, 10);
  s.mission_start_timeout_s =
      ms(c, "supervisor.mission_start_timeout_ms", s.mission_start_timeout_s, 1000, 600000);
  s.mission_start_wide_radius_m = c.get_double("supervisor.mission_start_wide_radius_m",
                                               s.mission_start_wide_radius_m, 0.01, 100);
  if (s.mission_start_wide_radius_m < s.mission_start_radius_m)
    throw config::ConfigError("supervisor.mission_start_wide_radius_m",
                              std::to_string(s.mission_start_wide_radius_m) +
                                  " is below supervisor.mission_start_radius_m (" +
                                  std::to_string(s.mission_start_radius_m) + ")");
  s.resume_mission = c.get_bool("supervisor.resume_mission", s.resume_mission);

  s.frame_check = FrameCheckSettings::from_config(c);

  GeofenceSettings& g = s.geofence;
  g.enabled = c.get_bool("geofence.enabled", g.enabled);
  g.braking_time_s = ms(c, "geofence.braking_time_ms", g.braking_time_s, 0, 10000);
  const auto lo = c.get_doubles("geofence.min_m", {g.min[0], g.min[1], g.min[2]}, -1000, 1000);
  const auto hi = c.get_doubles("geofence.max_m", {g.max[0], g.max[1], g.max[2]}, -1000, 1000);
  for (int i = 0; i < 3; ++i) {
    g.min[i] = lo[i];
    g.max[i] = hi[i];
    if (!(g.max[i] > g.min[i]))
      throw config::ConfigError("geofence.max_m", "[" + std::to_string(i) +
                                                      "] = " + std::to_string(g.max[i]) +
                                                      " is not above geofence.min_m");
  }
  return s;
}

}  // namespace quadtrack::daemon
