// Statistics of a flight (tracking error d of eq. 10, command bounds, solver
// time and residual) and the one-line JSON `quadtrack-sim run` prints.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "quadtrack/control/controller.hpp"

namespace quadtrack::sim {

struct FlightSummary {
  std::uint64_t ticks = 0;
  double duration_s = 0;
  double final_d_m = 0, rms_d_m = 0, max_d_m = 0;
  double max_abs_u = 0;
  double solve_us_p50 = 0, solve_us_p99 = 0, solve_us_max = 0;
  double residual_p50 = 0, residual_p99 = 0, residual_max = 0;
  std::uint64_t hover_ticks = 0;          // ticks a fault made the controller hover
  std::uint64_t solver_faults = 0;        // ticks with ControlResult::kSolverFault
  std::uint64_t not_converged_ticks = 0;  // ticks with ControlResult::kSolverNotConverged
  std::uint64_t estimate_faults = 0;
  std::uint64_t fault_episodes = 0;  // times a tick turned to a fault (hover) after kOk or at start
  double saturated_fraction = 0;     // of ticks with some |u_i| > 0.98
  // Swings of u_f or u_s from above +0.5 to below -0.5 (or back) per second, over
  // the second half of the flight: a sustained oscillation shows as ~2x its frequency.
  double swing_rate_hz = 0;
  // The vehicle's true position against w (FlightSimulator; d_m is from the measured pose).
  double true_rms_d_m = 0, true_max_d_m = 0;
  // A follow mission against a simulated target (FlightSimulator with a target):
  bool follow = false;
  double target_rms_d_m = 0, target_max_d_m = 0;  // |drone - (target + offset)|, true positions
  double target_mean_speed_mps = 0;               // of the true target
  double fence_excess_m = 0;     // furthest the drone went outside the geofence (0: never)
  double target_outside_s = 0;   // time the offset target spent outside the geofence
  double ref_max_speed_mps = 0;  // of the reference w handed to the controller
  double ref_max_accel_mps2 = 0;
  std::uint64_t abort_ticks = 0;  // ticks the reference asked to land (target lost)
};

// The q-quantile (0..1, nearest rank) of `values`; 0 if empty. Sorts a copy.
double quantile(std::vector<double> values, double q);

FlightSummary summarize(const std::vector<control::ControllerOutput>& rows);

// One JSON object on one line (no newline), keys as in FlightSummary.
std::string to_json(const FlightSummary& summary);

// The flight CSV: header row, then one row per tick.
void write_flight_csv(std::ostream& out, const std::vector<control::ControllerOutput>& rows);

}  // namespace quadtrack::sim
