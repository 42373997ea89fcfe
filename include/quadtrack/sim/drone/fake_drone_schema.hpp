// The keys of the fake AR.Drone (sim.drone.*) and of where it listens (the
// daemon's drone.host, drone.at_port, drone.navdata_port, read by the
// simulator with its own defaults: it binds to loopback, port 0 is
// ephemeral): the one place their defaults, ranges and units are written
// (config/schema.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::sim {

inline constexpr config::Key kFakeDroneKeys[] = {
    config::number("update_rate_hz", 200, 10, 2000, "Hz", "vehicle and link update rate"),
    config::integer("watchdog_ms", 50, 1, 10000, "ms",
                    "no command this long: state bit 30 until AT*COMWDG"),
    config::integer("command_hold_ms", 250, 1, 10000, "ms",
                    "a PCMD is held this long, then the drone hovers"),
    config::integer("drop_after_ms", 2000, 10, 60000, "ms",
                    "no command this long: client dropped, navdata stops"),
    config::number("demo_rate_hz", 15, 1, 1000, "Hz", "navdata rate in bootstrap and demo mode"),
    config::number("full_rate_hz", 200, 1, 1000, "Hz", "navdata rate in full mode"),
    config::flag("bootstrap_after_drop", true,
                 "a dropped client must redo the navdata_demo handshake"),
    config::text("initial_session_id", "00000000",
                 "8 hex digits; a multi-config session left active by another tool"),
    config::number("takeoff_s", 2.5, 0.1, 30, "s", "TAKING OFF duration"),
    config::number("takeoff_altitude_m", 1.0, 0.1, 5, "m", "altitude the take-off climbs to"),
    config::number("landing_speed_m_s", 0.5, 0.05, 5, "m/s", "LANDING descent rate"),
    config::number("hover_brake_per_s", 4.0, 0.1, 100, "1/s",
                   "how hard hover mode (PCMD flag 0) brakes"),
    config::number("battery_pct", 100, 0, 100, "%", "battery at start"),
    config::number("battery_drain_pct_per_min", 8, 0, 6000, "%/min", "while the motors run"),
    config::number("battery_low_pct", 20, 0, 100, "%",
                   "below: state bit 15, no take-off, lands by itself"),
    config::number("model_euler_angle_max", 0.2094, 0.01, 0.52, "rad",
                   "the limits plant.model was identified at"),
    config::number("model_control_vz_max", 0.7, 0.05, 2, "m/s", "the same"),
    config::number("model_control_yaw", 1.745, 0.1, 6.11, "rad/s", "the same"),
    config::number("navdata_noise.velocity_m_s", 0, 0, 1, "m/s", "vx, vy (optical flow)"),
    config::number("navdata_noise.tilt_deg", 0, 0, 10, "deg", "theta, phi"),
    config::number("navdata_noise.altitude_m", 0, 0, 1, "m", "ultrasound"),
    config::integer("navdata_noise.seed", 1, 0, 1 << 30, "", "seed of the navdata noise"),
};
inline constexpr config::Schema kFakeDroneSchema{"fake AR.Drone", kFakeDroneKeys};

inline constexpr config::Key kFakeDroneEndpointKeys[] = {
    config::text("host", "127.0.0.1", "IPv4 the fake drone binds"),
    config::integer("at_port", 5556, 0, 65535, "", "its AT port (0 = ephemeral)"),
    config::integer("navdata_port", 5554, 0, 65535, "", "its navdata port (0 = ephemeral)"),
};
inline constexpr config::Schema kFakeDroneEndpointSchema{"fake AR.Drone's sockets",
                                                         kFakeDroneEndpointKeys};

}  // namespace quadtrack::sim
