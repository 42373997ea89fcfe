// The keys of the daemon's flight log (logging.*) and telemetry (telemetry.*):
// the one place their defaults, ranges and units are written (config/schema.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::daemon {

inline constexpr config::Key kFlightLogKeys[] = {
    config::text("flight_dir", "", "one flight-log CSV per flight here; \"\" = none"),
    config::number("max_flight_log_mb", 200, 0.001, 1e6, "MB", "cap per flight file"),
    config::integer("flight_log_ring_rows", 4096, 16, 1 << 20, "",
                    "rows buffered for the writer thread"),
};
inline constexpr config::Schema kFlightLogSchema{"flight log", kFlightLogKeys};

inline constexpr config::Key kTelemetryKeys[] = {
    config::flag("enabled", false, "stream the status to PlotJuggler (JSON over UDP)"),
    config::text("address", "127.0.0.1", "IPv4 to send to"),
    config::integer("port", 9870, 1, 65535, "", "PlotJuggler's UDP server port"),
    config::number("rate_hz", 20, 0.1, 1000, "Hz", "datagrams per second at most"),
};
inline constexpr config::Schema kTelemetrySchema{"telemetry", kTelemetryKeys};

}  // namespace quadtrack::daemon
