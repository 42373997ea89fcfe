// The keys of the simulated vehicle (plant.*, with attitude.*; its model.*
// is model/model_schema.hpp's): the one place their defaults, ranges and units
// are written (config/schema.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::plant {

inline constexpr config::Key kPlantKeys[] = {
    config::choice("type", "paper", "paper|attitude",
                   "eq. (3) (the controller's own model), or the AR.Drone's attitude loop"),
    config::number("rate_hz", 500, 10, 100000, "Hz", "RK4 integration rate"),
    config::number("attitude.c1", 0.58, 0.01, 100, "1/s", "horizontal velocity response"),
    config::number("attitude.c2", 17.8, 0.01, 1000, "m/s",
                   "velocity per unit horizontal thrust component"),
    config::number("attitude.c3", 10.0, 0.1, 1000, "1/s", "the tilt follows its command"),
    config::number("attitude.c5", 10.0, 0.1, 1000, "1/s", "the yaw rate follows its command"),
    config::number("attitude.c7", 1.4, 0.1, 1000, "1/s", "the climb rate follows its command"),
    config::number("attitude.mocap_latency_s", 0.01, 0, 1, "s", "the mocap pose is this old"),
    config::number("attitude.velocity_noise_m_s", 0.02, 0, 1, "m/s",
                   "std. dev. of navdata's vx, vy, vz"),
    config::number("attitude.angle_noise_rad", 0.002, 0, 0.5, "rad",
                   "std. dev. of navdata's tilt and yaw"),
    config::number("velocity_gain_scale", 1.0, 0.01, 100, "",
                   "mismatch: horizontal acceleration per PCMD x this"),
    config::number("input_lag_s", 0.0, 0, 10, "s", "first-order lag on the applied inputs"),
    config::number("actuation_delay_s", 0.0, 0, 2, "s",
                   "pure delay from command to actuation (0.1 on the attitude plant)"),
    config::number("position_noise_m", 0.0, 0, 1, "m", "std. dev. of mocap position noise"),
    config::number("yaw_noise_rad", 0.0, 0, 1, "rad", "std. dev. of mocap yaw noise"),
    config::integer("noise_seed", 1, 0, 1 << 30, "", "seed of the noise generator"),
};
inline constexpr config::Schema kPlantSchema{"simulated vehicle", kPlantKeys};

// tum_ardrone's filter assumes this from command to effect on the real drone:
// the attitude plant's actuation_delay_s unless set.
inline constexpr double kAttitudeActuationDelayS = 0.1;

}  // namespace quadtrack::plant
