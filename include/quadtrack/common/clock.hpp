// The one clock of the whole tree. Every component that takes a time takes a
// quadtrack::TimePoint on this monotonic clock, so the daemon can drive them
// all from the real clock and replay or tests from a virtual one. The pure
// control code takes seconds (double) on the same clock: seconds_since()
// converts once, at the seam.
#pragma once

#include <chrono>

namespace quadtrack {

using Clock = std::chrono::steady_clock;
using TimePoint = Clock::time_point;
using Duration = Clock::duration;

// Seconds from `origin` to `t` (negative if t is earlier).
inline double seconds_since(TimePoint origin, TimePoint t) {
  return std::chrono::duration<double>(t - origin).count();
}

inline Duration from_seconds(double s) {
  return std::chrono::duration_cast<Duration>(std::chrono::duration<double>(s));
}

}  // namespace quadtrack
