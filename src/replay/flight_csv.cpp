#include "quadtrack/replay/flight_csv.hpp"

#include <cmath>
#include <limits>

#include "quadtrack/daemon/flight_log_row.hpp"

namespace quadtrack::replay {

bool FlightCsv::add(const ReplayTick& tick) {
  if (!ok_) return false;
  if (!header_) {
    header_ = true;
    ok_ = std::fprintf(out_, "%s\n", daemon::flight_log_header()) > 0;
  }
  const daemon::FlightLoopOutput& out = *tick.out;
  if (out.airborne && !airborne_) flight_start_ = tick.out->now;
  airborne_ = out.airborne;
  if (!out.airborne) return ok_;
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  daemon::FlightLogRow row = daemon::flight_log_row(out, tick.latency_us, kNaN);
  row.record.solve_us = kNaN;
  char line[daemon::kFlightLogRowMax + 2];
  const std::size_t n = daemon::format_flight_log_row(row, flight_start_, line, sizeof line - 1);
  if (n == 0) return ok_;
  line[n] = '\n';
  ok_ = std::fwrite(line, 1, n + 1, out_) == n + 1;
  return ok_;
}

}  // namespace quadtrack::replay
