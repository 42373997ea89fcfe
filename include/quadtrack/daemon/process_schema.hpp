// The keys of the daemon process itself (daemon.*, but the control socket's):
// the one place their defaults, ranges and units are written (config/schema.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::daemon {

inline constexpr config::Key kProcessKeys[] = {
    config::flag("autostart", false,
                 "take off once mocap and navdata are healthy, fly `mission`, land"),
    config::flag("exit_when_landed", false, "exit 0 once landed after a flight"),
    config::number("shutdown_timeout_ms", 20000, 100, 600000, "ms",
                   "SIGTERM in flight: wait this long for landed, then exit 75"),
    config::number("deadline_factor", 1.5, 1.05, 10, "",
                   "no pose for this many control periods: tick anyway"),
    config::integer("realtime.sched_fifo_priority", 0, 0, 99, "",
                    "0 = normal scheduling, else SCHED_FIFO at this priority"),
    config::flag("realtime.mlockall", false, "lock all pages in memory"),
    config::integer("realtime.cpu", -1, -1, 1023, "",
                    "pin the flight thread to this CPU (-1 = any)"),
    config::integer("warn_mocap_attempts", 5, 1, 100000, "",
                    "warn when the mocap server is still unreachable after this many attempts"),
};
inline constexpr config::Schema kProcessSchema{"the daemon process", kProcessKeys};

}  // namespace quadtrack::daemon
