// The keys of the target position control (control.tpc): the one place their
// defaults, ranges and units are written (config/schema.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::control {

inline constexpr config::Key kTpcKeys[] = {
    config::flag("enabled", true, "apply eq. (15); off: x_des = w"),
    config::choice("integral", "continuous", "continuous|per_sample",
                   "I = integral of e dt (K_I in 1/s), or the sum of e per tick"),
    config::number("x.kp", 2.0, 0, 100, "", "K_P of the x channel (the paper's 2)"),
    config::number("x.ki", 0.001, 0, 100, "", "K_I of the x channel (the paper's 0.001)"),
    config::number("y.kp", 3.0, 0, 100, "", "K_P of the y channel (the paper's 3)"),
    config::number("y.ki", 0.001, 0, 100, "", "K_I of the y channel (the paper's 0.001)"),
    config::number("z.kp", 0.0, 0, 100, "", "K_P of the z channel (0: w passes through)"),
    config::number("z.ki", 0.0, 0, 100, "", "K_I of the z channel"),
    config::number("yaw.kp", 0.0, 0, 100, "", "K_P of the yaw channel (0: w passes through)"),
    config::number("yaw.ki", 0.0, 0, 100, "", "K_I of the yaw channel"),
    config::number("max_shift_m", 1.0, 0, 100, "m",
                   "clamp of |x_des - w| per position channel (integrator frozen while clamped)"),
    config::number("max_shift_rad", 0.5, 0, 3.2, "rad", "the same for yaw"),
    config::number("along_track_ki", 0.0, 0, 100, "",
                   "beyond the paper: integral of the error along the reference's motion; 0 = off"),
};
inline constexpr config::Schema kTpcSchema{"target position control, eq. (15)", kTpcKeys};

}  // namespace quadtrack::control
