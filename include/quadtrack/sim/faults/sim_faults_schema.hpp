// The keys of the simulator's fault injection (sim.faults.*): a link's faults
// (sim.faults.at, .navdata, .mocap), a fault's time window (.mocap_blackout,
// .navdata_blackout, .spoof) and the rest. The one place their defaults,
// ranges and units are written (config/schema.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::sim {

inline constexpr config::Key kLinkFaultKeys[] = {
    config::number("loss_probability", 0, 0, 1, "", "each datagram is lost with this probability"),
    config::number("burst_probability", 0, 0, 1, "",
                   "per datagram: chance that a burst of losses starts"),
    config::integer("burst_length", 10, 1, 100000, "datagrams",
                    "consecutive datagrams one burst loses"),
    config::number("latency_ms", 0, 0, 10000, "ms", "added one-way delay"),
    config::within(config::number("jitter_ms", 0, 0, 10000, "ms",
                                  "the delay varies uniformly by +- this (order kept)"),
                   "[0, latency_ms]"),
    config::number("reorder_probability", 0, 0, 1, "",
                   "a datagram is held back reorder_ms more, so later ones overtake it"),
    config::number("reorder_ms", 25, 0, 10000, "ms", "how long a reordered datagram is held"),
    config::number("duplicate_probability", 0, 0, 1, "", "the datagram is delivered twice"),
    config::number("corrupt_probability", 0, 0, 1, "", "corrupt_bytes bytes of it are altered"),
    config::integer("corrupt_bytes", 1, 1, 64, "", "distinct bytes altered per corrupted datagram"),
    config::number("at_s", -1, -1, 86400, "s",
                   "-1 = from start-up; else from this long after the first take-off..."),
    config::number("duration_s", 0, 0, 86400, "s", "...for this long (0 = to the end)"),
};
inline constexpr config::Schema kLinkFaultSchema{"simulated link faults", kLinkFaultKeys};

inline constexpr config::Key kFaultWindowKeys[] = {
    config::number("at_s", -1, -1, 86400, "s", "after the first take-off (-1 = never)"),
    config::number("duration_s", 0, 0, 86400, "s", "for this long"),
};
inline constexpr config::Schema kFaultWindowSchema{"simulated fault window", kFaultWindowKeys};

inline constexpr config::Key kSimFaultKeys[] = {
    config::integer("seed", 1, 0, 1 << 30, "", "every random fault draws from this"),
    config::number("reboot.at_s", -1, -1, 86400, "s", "after the first take-off (-1 = never)"),
    config::number("reboot.down_s", 1.0, 0, 60, "s", "hears and sends nothing this long"),
    config::flag("reboot.airborne", true, "keeps hovering; false: a power cycle, set down landed"),
    config::numbers("wind.velocity_m_s", {0, 0}, -20, 20, "m/s", "mean wind, world x and y"),
    config::number("wind.gust_m_s", 0, 0, 20, "m/s", "std. dev. of a gust per axis"),
    config::number("wind.gust_time_constant_s", 2.0, 0.01, 600, "s",
                   "correlation time of the gust"),
    config::number("battery_sag.at_s", -1, -1, 86400, "s", "after the first take-off (-1 = never)"),
    config::number("battery_sag.drop_pct", 0, 0, 100, "%", "the battery reading drops this much"),
    config::text("spoof.address", "127.0.0.2", "IPv4 the forgeries come from (a local address)"),
    config::numbers("spoof.offset_m", {1, 0, 0}, -1000, 1000, "m",
                    "added to the forged mocap position (world frame)"),
    config::integer("spoof.seqno_ahead", 0, 0, 1000000000, "",
                    "the forged VRPN reports are numbered this far ahead"),
    config::flag("spoof.same_port", false, "the mocap forgeries come from the server's own socket"),
    config::number("spoof.ramp_s", 0, 0, 600, "s", "the mocap offset grows to offset_m over this"),
};
inline constexpr config::Schema kSimFaultSchema{"simulated faults", kSimFaultKeys};

}  // namespace quadtrack::sim
