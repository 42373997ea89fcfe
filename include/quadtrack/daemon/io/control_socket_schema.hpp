// The keys of the control socket (daemon.socket, daemon.control.*): the one
// place their defaults, ranges and units are written (config/schema.hpp).
// quadtrackctl takes its default socket from here.
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::daemon {

inline constexpr config::Key kControlSocketKeys[] = {
    config::text("socket", "/run/quadtrack/ctl.sock",
                 "path of the control Unix socket (<= 99 bytes); beside it PATH.urgent"),
    config::integer("control.max_clients", 8, 1, 1024, "", "connections served at once"),
    config::number("control.idle_timeout_s", 10.0, 0.01, 3600, "s",
                   "each request complete (and its reply read) within this of connect or the last "
                   "reply"),
    config::number("control.request_timeout_s", 1.0, 0.01, 3600, "s",
                   "a request begun (its first byte read) complete within this"),
};
inline constexpr config::Schema kControlSocketSchema{"control socket", kControlSocketKeys};

}  // namespace quadtrack::daemon
