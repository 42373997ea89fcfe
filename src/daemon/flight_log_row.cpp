#include "quadtrack/daemon/flight_log_row.hpp"

#include "quadtrack/daemon/io/daemon_status.hpp"

namespace quadtrack::daemon {

FlightLogRow flight_log_row(const FlightLoopOutput& out, double latency_us, double compute_us) {
  FlightLogRow row;
  row.record = out.control;
  row.time = out.now;
  set_text(row.state, to_string(out.supervisor.state));
  row.pose_age_ms = out.pose_age_s * 1e3;
  row.navdata_age_ms = out.navdata_age_s * 1e3;
  row.latency_us = latency_us;
  row.jitter_us = out.jitter_s * 1e6;
  row.compute_us = compute_us;
  row.battery_pct = out.battery_pct;
  return row;
}

}  // namespace quadtrack::daemon
