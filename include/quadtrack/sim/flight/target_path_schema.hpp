// The keys of the simulated target body (sim.target.*; its blackout and jump
// windows are sim/faults' kFaultWindowSchema): the one place their defaults,
// ranges and units are written (config/schema.hpp).
#pragma once

#include <numbers>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::sim {

inline constexpr config::Key kTargetPathKeys[] = {
    config::flag("enabled", false, "a moving target body for mission.type follow"),
    config::text("tracker", "target", "VRPN tracker name (not empty)"),
    config::choice("path", "random_walk", "square|random_walk|csv|ground_robot", "how it moves"),
    config::number("speed_mps", 0.2, 0.001, 10, "m/s",
                   "square: along it; random_walk: the bound; ground_robot: straight-line speed"),
    config::number("max_accel_mps2", 0.5, 0.001, 100, "m/s^2", "random_walk and ground_robot"),
    config::integer("seed", 1, 0, 1 << 30, "", "the random walk's and the robot's choices"),
    config::numbers("start", {0, 0}, -1000, 1000, "m",
                    "the square's first corner, or where the walk / robot starts"),
    config::number("height_m", 0.0, -100, 100, "m", "z of the target"),
    config::number("yaw_rad", 0, -std::numbers::pi, std::numbers::pi, "rad", "initial heading"),
    config::numbers("area_min_m", {-2, -2}, -1000, 1000, "m",
                    "x, y corner of the area random_walk and ground_robot stay in"),
    config::numbers("area_max_m", {2, 2}, -1000, 1000, "m", "more than 0.6 m above area_min_m"),
    config::number("square_side_m", 1.5, 0.01, 100, "m", "the square's side"),
    config::path("csv_file", "", "path csv: rows t,x,y,z,psi"),
    config::number("change_s", 1.0, 0.01, 1000, "s",
                   "random_walk: mean time between acceleration changes"),
    config::number("turn_rate_rad_s", 1.0, 0.01, 100, "rad/s", "ground_robot: turn rate"),
    config::number("mean_straight_s", 4.0, 0.01, 1000, "s",
                   "ground_robot: mean time between turns"),
    config::number("position_noise_m", 0.0, 0, 1, "m",
                   "std. dev. per axis on the observed position"),
    config::numbers("jump.offset_m", {2, 0, 0}, -100, 100, "m",
                    "added to the observed position while the jump lasts"),
};
inline constexpr config::Schema kTargetPathSchema{"simulated target", kTargetPathKeys};

}  // namespace quadtrack::sim
