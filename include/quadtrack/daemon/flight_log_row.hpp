// A flight-loop tick as a flight-log row (daemon/io/flight_log.hpp): the one
// place both quadtrackd's flight log and the replay's flight CSV fill it, so
// that a replay's rows line up with the flight's column for column.
#pragma once

#include "quadtrack/daemon/flight_loop.hpp"
#include "quadtrack/daemon/io/flight_log.hpp"

namespace quadtrack::daemon {

// `latency_us`: pose receive -> the datagram sent for it (NaN if none);
// `compute_us`: the tick's work (NaN where not measured).
FlightLogRow flight_log_row(const FlightLoopOutput& out, double latency_us, double compute_us);

}  // namespace quadtrack::daemon
