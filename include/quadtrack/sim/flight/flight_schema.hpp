// The keys of quadtrack-sim run's in-process flight (sim.flight.*): the one
// place their defaults, ranges and units are written (config/schema.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::sim {

inline constexpr config::Key kFlightKeys[] = {
    config::numbers("initial_state", {0, 0, 0, 0, 0, 0}, -1000, 1000, "",
                    "x, y, z (m), psi (rad), vx_V, vy_V (m/s); eq. (7)"),
    config::flag("navdata_velocity", true,
                 "the plant's vehicle-frame velocity is fed as navdata each tick"),
};
inline constexpr config::Schema kFlightSchema{"in-process flight", kFlightKeys};

}  // namespace quadtrack::sim
