// The flight-log row: one CSV line per controller tick, shared by the
// simulator's flight CSV and the daemon's flight log so both read the same.
#pragma once

#include <cstddef>

#include "quadtrack/control/controller.hpp"

namespace quadtrack::control {

// The header row (no newline): t, mission_t, mode, result, segment, w_*, x_des_*,
// the 6 states, the 4 controls, d, solve_us, residual, iterations, status columns,
// the TPC shift and, last, the measured pose (pose_t, pose_x .. pose_psi) and
// mismatch_ratio (measured / model gain; empty fields are unknown).
const char* flight_csv_header();

// Formats one row (no newline) into `buffer`; returns its length, or 0 if it
// did not fit (kFlightCsvRowMax always fits). Allocates nothing.
inline constexpr std::size_t kFlightCsvRowMax = 1024;
std::size_t format_flight_csv_row(const ControllerOutput& row, char* buffer, std::size_t size);

}  // namespace quadtrack::control
