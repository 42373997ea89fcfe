// The keys of the geofence box (geofence.*): the one place their defaults,
// ranges and units are written (config/schema.hpp). Here, below the daemon,
// because two read them: the supervisor (it lands outside the box) and the
// missions that keep their reference inside it (fence_box.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::control {

inline constexpr config::Key kGeofenceKeys[] = {
    config::flag("enabled", true, "keep the drone in the box"),
    config::numbers("min_m", {-3, -3, -0.5}, -1000, 1000, "m", "x, y, z lower corner"),
    config::numbers("max_m", {3, 3, 3}, -1000, 1000, "m", "upper corner, above min_m"),
    config::number("braking_time_ms", 500, 0, 10000, "ms",
                   "the fence acts on position + mocap velocity x this"),
};
inline constexpr config::Schema kGeofenceSchema{"geofence box (world frame)", kGeofenceKeys};

}  // namespace quadtrack::control
