// The replay's flight CSV: the daemon's flight-log columns and rows
// (daemon/io/flight_log.hpp: the airborne ticks, flight_s from take-off), so
// that tools/plot_flight.py overlays a replay on the flight it replays. What
// a replay cannot know is NaN: compute_us, and solve_us (the replaying
// machine's solver time: left out so that every run writes the same bytes).
// latency_us is the recorded one (pose receive -> the datagram the daemon
// sent for it). Several flights in one capture go into one file, flight_s
// starting again at each take-off.
#pragma once

#include <cstdio>

#include "quadtrack/replay/replayer.hpp"

namespace quadtrack::replay {

class FlightCsv {
 public:
  explicit FlightCsv(std::FILE* out) : out_(out) {}
  // Writes the header with the first call, then a row for each airborne tick.
  // False once a write failed.
  bool add(const ReplayTick& tick);

 private:
  std::FILE* out_;
  bool header_ = false;
  bool airborne_ = false;
  bool ok_ = true;
  TimePoint flight_start_{};
};

}  // namespace quadtrack::replay
