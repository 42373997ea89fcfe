// The keys of the VRPN client (mocap.*) and of a mocap frame (mocap.frame.*,
// also the simulator's sim.vrpn.frame.*): the one place their defaults, ranges
// and units are written (config/schema.hpp). mocap.extra_trackers, a list of
// {name, sensor} maps, is read by hand (no schema type holds a list of maps).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::mocap {

inline constexpr config::Key kClientKeys[] = {
    config::text("tracker", "drone1@127.0.0.1:3883",
                 "rigid body @ server: name@host[:port] (call-back) or name@tcp://host:port"),
    config::integer("sensor", 0, 0, 65535, "", "the rigid body's sensor number"),
    config::text("local_address", "", "IPv4 to listen on and announce (call-back); \"\" = auto"),
    config::integer("local_tcp_port", 0, 0, 65535, "", "call-back listen port (0 = ephemeral)"),
    config::integer("local_udp_port", 0, 0, 65535, "", "UDP report port (0 = ephemeral)"),
    config::integer("request_interval_ms", 1000, 10, 10000, "ms",
                    "call-back requests repeat this often until called back"),
    config::integer("reconnect_initial_ms", 100, 1, 60000, "ms",
                    "back-off after a lost link, doubling..."),
    config::within(config::integer("reconnect_max_ms", 2000, 1, 60000, "ms", "...up to this"),
                   "[reconnect_initial_ms, 60000]"),
    config::integer("handshake_timeout_ms", 2000, 10, 60000, "ms",
                    "TCP connect and cookie exchange"),
    config::integer("link_timeout_ms", 3000, 0, 60000, "ms",
                    "nothing received this long: reconnect (0 = never)"),
    config::integer("ping_interval_ms", 1000, 0, 60000, "ms", "liveness ping (0 = none)"),
    config::integer("stale_ms", 100, 1, 10000, "ms", "a pose older than this is stale"),
};
inline constexpr config::Schema kClientSchema{"VRPN client", kClientKeys};

inline constexpr config::Key kFrameKeys[] = {
    config::choice("up_axis", "z", "z|y", "the mocap system's up axis"),
    config::numbers("rotation_rpy_deg", {0, 0, 0}, -360, 360, "deg",
                    "fixed rotation mocap -> world, Rz*Ry*Rx"),
    config::numbers("offset_m", {0, 0, 0}, -1000, 1000, "m", "world position of the mocap origin"),
};
inline constexpr config::Schema kFrameSchema{"mocap frame -> world frame", kFrameKeys};

}  // namespace quadtrack::mocap
