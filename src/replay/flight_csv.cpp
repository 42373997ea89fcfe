#include "quadtrack/replay/flight_csv.hpp"

#include <cmath>
#include <limits>

#include "quadtrack/daemon/io/daemon_status.hpp"
#include "quadtrack/daemon/io/flight_log.hpp"
#include "quadtrack/daemon/supervisor.hpp"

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
  daemon::FlightLogRow row;
  row.record = out.control;
  row.record.solve_us = kNaN;
  row.time = tick.out->now;
  daemon::set_text(row.state, daemon::to_string(out.supervisor.state));
  row.pose_age_ms = out.pose_age_s * 1e3;
  row.navdata_age_ms = out.navdata_age_s * 1e3;
  row.latency_us = tick.latency_us;
  row.jitter_us = out.jitter_s * 1e6;
  row.compute_us = kNaN;
  row.battery_pct = out.battery_pct;
  char line[daemon::kFlightLogRowMax + 2];
  const std::size_t n = daemon::format_flight_log_row(row, flight_start_, line, sizeof line - 1);
  if (n == 0) return ok_;
  line[n] = '\n';
  ok_ = std::fwrite(line, 1, n + 1, out_) == n + 1;
  return ok_;
}

}  // namespace quadtrack::replay
