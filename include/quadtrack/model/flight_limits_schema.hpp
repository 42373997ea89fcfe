// The keys of the drone's flight limits (drone.limits.*, CONFIG control:*):
// what a PCMD of 1 means in tilt, climb rate and yaw rate. The one place their
// defaults, ranges and units are written (config/schema.hpp). Here, at the
// model, because two read them: the session sends them to the drone, and the
// simulator's plants scale a PCMD by them.
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::model {

inline constexpr config::Key kFlightLimitsKeys[] = {
    config::number("euler_angle_max", 0.2094, 0.0, 0.52, "rad", "tilt at full PCMD roll/pitch"),
    config::number("control_vz_max", 0.7, 0.2, 2.0, "m/s", "climb rate at full PCMD gaz"),
    config::number("control_yaw", 1.745, 0.7, 6.11, "rad/s", "yaw rate at full PCMD yaw"),
    config::number("altitude_max", 3.0, 0.5, 100.0, "m", "the drone's ceiling"),
    config::flag("outdoor", false, "control:outdoor (the drone's outdoor limit set)"),
    config::flag("flight_without_shell", false, "control:flight_without_shell (outdoor hull)"),
};
inline constexpr config::Schema kFlightLimitsSchema{"AR.Drone flight limits", kFlightLimitsKeys};

}  // namespace quadtrack::model
