// The keys of a mission (mission.*, and each missions.<name>.*) and of its
// identify type (<mission>.identify.*): the one place their defaults, ranges
// and units are written (config/schema.hpp). The follow type has its own
// (follow/follow_schema.hpp); waypoints.points, a list of points, is read by
// hand (no schema type holds a list of lists).
#pragma once

#include <numbers>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::control {

inline constexpr double kMaxCoordinateM = 1000;  // |x|, |y|, |z| of any point a mission names
inline constexpr double kMaxMissionSpeedMps = 10;

inline constexpr config::Key kMissionKeys[] = {
    config::choice("type", "hover", "hover|ramp|square|waypoints|csv|follow|identify",
                   "which reference w(t) to fly"),
    config::number("duration_s", 30, 0.01, 86400, "s", "length of a simulated flight"),
    config::numbers("hover.position", {0, 0, 1.5}, -kMaxCoordinateM, kMaxCoordinateM, "m",
                    "where to hover"),
    config::number("hover.yaw_rad", 0, -std::numbers::pi, std::numbers::pi, "rad", "its yaw"),
    config::numbers("ramp.start", {0, 0, 1.5}, -kMaxCoordinateM, kMaxCoordinateM, "m",
                    "eq. (9): w(t) = start + velocity t"),
    config::numbers("ramp.velocity", {0.2, 0, 0}, -kMaxMissionSpeedMps, kMaxMissionSpeedMps, "m/s",
                    "the ramp's velocity"),
    config::number("ramp.yaw_rad", 0, -std::numbers::pi, std::numbers::pi, "rad", "its yaw"),
    config::number("square.side_m", 1.5, 0.01, 100, "m", "the paper's square (Figs. 8-10)"),
    config::number("square.speed_mps", 0.2, 0.001, kMaxMissionSpeedMps, "m/s", "along its sides"),
    config::number("square.altitude_m", 1.5, -kMaxCoordinateM, 100, "m", "its height"),
    config::numbers("square.origin", {0, 0}, -kMaxCoordinateM, kMaxCoordinateM, "m",
                    "the first corner (x, y)"),
    config::number("square.yaw_rad", 0, -std::numbers::pi, std::numbers::pi, "rad", "its yaw"),
    config::choice("square.direction", "ccw", "ccw|cw", "first leg along +x either way"),
    config::integer("square.laps", 1, 0, 1000, "", "0 = without end"),
    config::number("waypoints.speed_mps", 0.2, 0.001, kMaxMissionSpeedMps, "m/s", "along the path"),
    config::flag("waypoints.loop", false, "back to the first point, without end"),
    config::path("csv.file", "", "rows t,x,y,z,psi; required for type csv"),
};
inline constexpr config::Schema kMissionSchema{"mission", kMissionKeys};

inline constexpr config::Key kIdentifyKeys[] = {
    config::numbers("start", {0, 0, 1.5}, -kMaxCoordinateM, kMaxCoordinateM, "m",
                    "where each axis starts and the flight ends"),
    config::number("yaw_rad", 0, -std::numbers::pi, std::numbers::pi, "rad", "yaw held"),
    config::number("step_m", 0.4, 0.05, 2, "m", "x and y step (and largest chirp) amplitude"),
    config::number("step_z_m", 0.25, 0.05, 1, "m", "z step amplitude"),
    config::number("step_yaw_rad", 0.5, 0.05, 1.5, "rad", "yaw step amplitude"),
    config::number("hold_s", 1.0, 0.5, 10, "s", "each step and return to start is held this long"),
    config::number("chirp_s", 3.0, 1, 30, "s", "chirp length per axis"),
    config::numbers("chirp_hz", {0.2, 1.0}, 0.05, 5, "Hz", "the chirp sweeps up from start to end"),
    config::number("chirp_accel_mps2", 0.5, 0.05, 2, "m/s^2",
                   "x, y chirp amplitude: peak reference acceleration"),
    config::number("fence_margin_m", 0.3, 0, 10, "m",
                   "start +- the step amplitudes stay this far inside geofence.*"),
};
inline constexpr config::Schema kIdentifySchema{"identify mission", kIdentifyKeys};

}  // namespace quadtrack::control
