// The keys of the prediction model of eq. (3) (`model`, and the simulated
// plant's `plant.model`): the one place their defaults, ranges and units are
// written (config/schema.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::model {

inline constexpr config::Key kModelKeys[] = {
    config::number("velocity_damping", -0.5092, -50, 0, "1/s", "d(v_V)/dt per v_V"),
    config::number("velocity_gain", 1.458, 1e-3, 100, "m/s^2 per unit u_f/u_s",
                   "d(v_V)/dt per unit pitch / roll command"),
    config::number("climb_gain", 1.0, 1e-3, 100, "m/s per unit u_z", "climb rate per unit u_z"),
    config::number("yaw_rate_gain", 1.6, 1e-3, 100, "rad/s per unit u_psi",
                   "yaw rate per unit u_psi"),
};
inline constexpr config::Schema kModelSchema{"prediction model, eq. (3)", kModelKeys};

}  // namespace quadtrack::model
