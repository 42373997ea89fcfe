// The keys of the flight supervisor: its failsafe thresholds (failsafe.*) and
// take-off and mission rules (supervisor.*, but supervisor.frame_check.*): the
// one place their defaults, ranges and units are written (config/schema.hpp).
// The geofence box (geofence.*) has its table in control/follow/geofence_schema.hpp.
// Times are ms here, s in the settings.
#pragma once

#include "quadtrack/config/schema.hpp"
#include "quadtrack/control/follow/geofence_schema.hpp"

namespace quadtrack::daemon {

inline constexpr config::Key kFailsafeKeys[] = {
    config::number("mocap_stale_ms", 150, 1, 10000, "ms", "an older pose is stale: hover..."),
    config::number("mocap_grace_ms", 1000, 0, 60000, "ms",
                   "...and land if it stays stale this long"),
    config::number("navdata_stale_ms", 500, 1, 60000, "ms", "older navdata is lost: hover..."),
    config::number("navdata_grace_ms", 2000, 0, 60000, "ms", "...and land if it persists"),
    config::number("geofence_grace_ms", 1000, 0, 60000, "ms",
                   "outside the geofence: hover, then land after this"),
    config::number("controller_grace_ms", 2000, 0, 60000, "ms",
                   "solver or estimate fault: hover, then land after this"),
    config::number("frame_mismatch_grace_ms", 1000, 0, 60000, "ms",
                   "mocap and navdata disagree in flight: hover, then land after this"),
    config::number("battery_land_pct", 25, 0, 100, "%", "below this in flight: land at once"),
};
inline constexpr config::Schema kFailsafeSchema{"failsafe thresholds", kFailsafeKeys};

inline constexpr config::Key kSupervisorKeys[] = {
    config::number("battery_takeoff_pct", 30, 0, 100, "%",
                   "no take-off below (at least failsafe.battery_land_pct)"),
    config::number("takeoff_timeout_ms", 10000, 100, 120000, "ms", "not flying by then: land"),
    config::number("land_retry_ms", 5000, 100, 120000, "ms",
                   "the land request repeats this often while airborne"),
    config::number("mission_start_radius_m", 0.15, 0.01, 100, "m",
                   "a mission starts once within this of its start point..."),
    config::number("mission_start_speed_m_s", 0.1, 0.01, 10, "m/s", "... and slower than this"),
    config::number("mission_start_timeout_ms", 30000, 1000, 600000, "ms",
                   "not at the start point this long after setting out: start wide or abandon"),
    config::number("mission_start_wide_radius_m", 0.5, 0.01, 100, "m",
                   "how far off a mission may still start after the timeout (>= the radius)"),
    config::flag("resume_mission", false,
                 "a fault that clears within its grace resumes the mission (else hold there)"),
};
inline constexpr config::Schema kSupervisorSchema{"take-off and mission rules", kSupervisorKeys};

// The geofence box: its table is control's (the follow missions read it too).
using control::kGeofenceSchema;

}  // namespace quadtrack::daemon
