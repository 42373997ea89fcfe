#include "quadtrack/sim/flight/flight_summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "quadtrack/control/flight_record.hpp"

namespace quadtrack::sim {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const double rank = std::clamp(q, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  return values[static_cast<std::size_t>(std::lround(rank))];
}

FlightSummary summarize(const std::vector<control::ControllerOutput>& rows) {
  FlightSummary s;
  s.ticks = rows.size();
  if (rows.empty()) return s;
  s.duration_s = rows.back().t - rows.front().t;
  std::vector<double> solve_us, residual;
  solve_us.reserve(rows.size());
  residual.reserve(rows.size());
  double sum_sq = 0;
  std::uint64_t saturated = 0;
  bool in_fault = false;
  int swing_sign[2] = {0, 0};
  std::uint64_t swings = 0;
  const double half_t = 0.5 * (rows.front().t + rows.back().t);
  for (const auto& r : rows) {
    if (r.u.cwiseAbs().maxCoeff() > 0.98) ++saturated;
    const bool fault = control::is_fault(r.result);
    if (fault && !in_fault) ++s.fault_episodes;
    in_fault = fault;
    for (int axis = 0; axis < 2; ++axis) {
      const double u = r.u(axis);
      const int sign = u > 0.5 ? 1 : (u < -0.5 ? -1 : 0);
      if (sign != 0 && sign == -swing_sign[axis] && r.t >= half_t) ++swings;
      if (sign != 0) swing_sign[axis] = sign;
    }
    sum_sq += r.d_m * r.d_m;
    s.max_d_m = std::max(s.max_d_m, r.d_m);
    s.max_abs_u = std::max(s.max_abs_u, r.u.cwiseAbs().maxCoeff());
    if (r.mode == control::ControlMode::kHover) ++s.hover_ticks;
    if (r.result == control::ControlResult::kSolverFault) ++s.solver_faults;
    if (r.result == control::ControlResult::kSolverNotConverged) ++s.not_converged_ticks;
    if (r.result == control::ControlResult::kEstimateFault) ++s.estimate_faults;
    if (r.nmpc_status == control::NmpcStatus::kOk) {
      solve_us.push_back(r.solve_us);
      residual.push_back(r.residual);
    }
  }
  s.saturated_fraction = static_cast<double>(saturated) / static_cast<double>(rows.size());
  const double half_s = rows.back().t - half_t;
  s.swing_rate_hz = half_s > 0 ? static_cast<double>(swings) / half_s : 0.0;
  s.final_d_m = rows.back().d_m;
  s.rms_d_m = std::sqrt(sum_sq / static_cast<double>(rows.size()));
  s.solve_us_p50 = quantile(solve_us, 0.5);
  s.solve_us_p99 = quantile(solve_us, 0.99);
  s.solve_us_max = quantile(solve_us, 1.0);
  s.residual_p50 = quantile(residual, 0.5);
  s.residual_p99 = quantile(residual, 0.99);
  s.residual_max = quantile(residual, 1.0);
  return s;
}

std::string to_json(const FlightSummary& s) {
  char buffer[1024];
  std::snprintf(buffer, sizeof buffer,
                "{\"ticks\":%llu,\"duration_s\":%.3f,\"final_d_m\":%.5f,\"rms_d_m\":%.5f,"
                "\"max_d_m\":%.5f,\"max_abs_u\":%.5f,\"solve_us_p50\":%.2f,"
                "\"solve_us_p99\":%.2f,\"solve_us_max\":%.2f,\"residual_p50\":%.3g,"
                "\"residual_p99\":%.3g,\"residual_max\":%.3g,\"hover_ticks\":%llu,"
                "\"solver_faults\":%llu,\"not_converged_ticks\":%llu,\"estimate_faults\":%llu,"
                "\"fault_episodes\":%llu,\"saturated_fraction\":%.5f,\"swing_rate_hz\":%.4f,"
                "\"true_rms_d_m\":%.5f,\"true_max_d_m\":%.5f}",
                static_cast<unsigned long long>(s.ticks), s.duration_s, s.final_d_m, s.rms_d_m,
                s.max_d_m, s.max_abs_u, s.solve_us_p50, s.solve_us_p99, s.solve_us_max,
                s.residual_p50, s.residual_p99, s.residual_max,
                static_cast<unsigned long long>(s.hover_ticks),
                static_cast<unsigned long long>(s.solver_faults),
                static_cast<unsigned long long>(s.not_converged_ticks),
                static_cast<unsigned long long>(s.estimate_faults),
                static_cast<unsigned long long>(s.fault_episodes), s.saturated_fraction,
                s.swing_rate_hz, s.true_rms_d_m, s.true_max_d_m);
  std::string json = buffer;
  if (s.follow) {
    std::snprintf(buffer, sizeof buffer,
                  ",\"target_rms_d_m\":%.5f,\"target_max_d_m\":%.5f,"
                  "\"target_mean_speed_mps\":%.4f,\"fence_excess_m\":%.4f,"
                  "\"target_outside_s\":%.3f,\"ref_max_speed_mps\":%.4f,"
                  "\"ref_max_accel_mps2\":%.4f,\"abort_ticks\":%llu}",
                  s.target_rms_d_m, s.target_max_d_m, s.target_mean_speed_mps, s.fence_excess_m,
                  s.target_outside_s, s.ref_max_speed_mps, s.ref_max_accel_mps2,
                  static_cast<unsigned long long>(s.abort_ticks));
    json.pop_back();  // the closing brace
    json += buffer;
  }
  return json;
}

void write_flight_csv(std::ostream& out, const std::vector<control::ControllerOutput>& rows) {
  out << control::flight_csv_header() << '\n';
  char line[control::kFlightCsvRowMax];
  for (const auto& r : rows) {
    const std::size_t n = control::format_flight_csv_row(r, line, sizeof line);
    out.write(line, static_cast<std::streamsize>(n));
    out << '\n';
  }
}

}  // namespace quadtrack::sim
