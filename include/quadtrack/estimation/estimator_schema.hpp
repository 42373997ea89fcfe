// The keys of the state estimator (control.estimator.*, with kalman.*) and of
// its jump gate (control.estimator.jump_gate.*): the one place their defaults,
// ranges and units are written (config/schema.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::estimation {

inline constexpr config::Key kEstimatorKeys[] = {
    config::choice("type", "kalman", "kalman|differencing",
                   "EKF on eq. (3), or filtered differences of mocap positions"),
    config::choice("velocity_source", "auto", "mocap|navdata|auto",
                   "where vx_V, vy_V come from (auto: navdata while fresh)"),
    config::number("velocity_cutoff_hz", 10.0, 0.1, 1000, "Hz",
                   "differencing: low-pass on differenced mocap velocity"),
    config::number("min_dt_s", 0.002, 0, 1, "s", "closer poses are not differenced"),
    config::number("max_dt_s", 0.2, 1e-3, 10, "s",
                   "a longer gap restarts differencing (above min_dt_s)"),
    config::number("pose_timeout_s", 0.25, 1e-3, 10, "s", "an older pose makes the estimate stale"),
    config::number("velocity_timeout_s", 0.25, 1e-3, 10, "s", "older navdata velocity is not used"),
    config::number("latency_compensation_s", 0.0, 0, 1, "s",
                   "predict the estimate this far ahead with the commands sent"),
    config::number("kalman.position_noise_m", 0.002, 1e-6, 1, "m", "mocap position noise"),
    config::number("kalman.yaw_noise_rad", 0.005, 1e-6, 1, "rad", "mocap yaw noise"),
    config::number("kalman.velocity_noise_mps", 0.05, 1e-6, 10, "m/s", "navdata velocity noise"),
    config::number("kalman.position_process_noise", 0.002, 0, 100, "m/s/sqrt(Hz)",
                   "unmodelled velocity on x, y, z"),
    config::number("kalman.yaw_process_noise", 0.05, 0, 100, "rad/s/sqrt(Hz)",
                   "unmodelled yaw rate"),
    config::number("kalman.velocity_process_noise", 0.01, 0, 100, "m/s^2/sqrt(Hz)",
                   "unmodelled force on vx_V, vy_V"),
    config::number("kalman.initial_velocity_std_mps", 1.0, 1e-3, 100, "m/s",
                   "velocity uncertainty at the first pose"),
};
inline constexpr config::Schema kEstimatorSchema{"state estimator", kEstimatorKeys};

inline constexpr config::Key kJumpGateKeys[] = {
    config::flag("enabled", true, "refuse poses out of the vehicle's reach"),
    config::number("position_m", 0.1, 0.001, 100, "m", "allowed beyond the speed bound"),
    config::number("speed_mps", 5.0, 0.1, 100, "m/s", "the fastest the vehicle moves"),
    config::number("yaw_rad", 0.3, 0.001, 3.2, "rad", "allowed beyond the yaw-rate bound"),
    config::number("yaw_rate_rad_s", 6.0, 0.1, 100, "rad/s", "the fastest it turns"),
    config::number("horizon_s", 0.25, 0.001, 60, "s",
                   "the speed terms count at most this long since the last accepted pose"),
    config::number("relocate_s", 2.0, 0.01, 60, "s",
                   "refused poses consistent this long are a re-location"),
};
inline constexpr config::Schema kJumpGateSchema{"mocap jump gate", kJumpGateKeys};

}  // namespace quadtrack::estimation
