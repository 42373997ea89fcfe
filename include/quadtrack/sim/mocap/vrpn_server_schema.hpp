// The keys of the simulator's VRPN server (sim.vrpn.*; its frame is
// mocap/mocap_schema.hpp's kFrameSchema at sim.vrpn.frame): the one place
// their defaults, ranges and units are written (config/schema.hpp).
// sim.vrpn.trackers, a list of {name, sensors} maps, is read by hand.
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::sim {

inline constexpr config::Key kVrpnServerKeys[] = {
    config::text("address", "127.0.0.1", "IPv4 to bind, TCP and UDP (0.0.0.0 = every interface)"),
    config::integer("port", 3883, 0, 65535, "",
                    "TCP listener and UDP request port (0 = ephemeral)"),
    config::number("rate_hz", 100, 1, 1000, "Hz", "report rate"),
    config::choice("frame_error", "none",
                   "none|yaw_90|yaw_180|swap_xy|mirror_x|y_up|tilt_10|swap_body",
                   "a mocap setup mistake in the published pose (navdata stays true)"),
    config::number("frame_error_at_s", 0, 0, 86400, "s", "swap_body: after the first take-off"),
    config::numbers("frame_error_offset_m", {0.05, 0.05, 0}, -100, 100, "m",
                    "swap_body: where the other object rests, from the drone"),
    config::number("position_noise_m", 0, 0, 1, "m", "std. dev. per axis added to each report"),
    config::number("yaw_noise_rad", 0, 0, 1, "rad", "std. dev. of a rotation about z"),
    config::number("dropout_probability", 0, 0, 1, "",
                   "per tracker and cycle: chance that a dropout starts"),
    config::integer("dropout_cycles", 1, 1, 100000, "", "report cycles one dropout lasts"),
    config::integer("noise_seed", 1, 0, 1 << 30, "", "seed of the noise and dropout generator"),
    config::flag("callback_same_source", true, "call back only the address a request came from"),
    config::integer("max_links", 256, 1, 256, "", "as the reference library"),
};
inline constexpr config::Schema kVrpnServerSchema{"simulated VRPN server", kVrpnServerKeys};

}  // namespace quadtrack::sim
