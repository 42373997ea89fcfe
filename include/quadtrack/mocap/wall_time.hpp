// The time stamp VRPN puts in every message header: the sender's wall clock
// (gettimeofday in the reference), seconds and microseconds.
#pragma once

#include <chrono>
#include <cstdint>

#include "quadtrack/mocap/vrpn_message.hpp"

namespace quadtrack::mocap {

inline vrpn::TimeValue to_time_value(std::chrono::system_clock::time_point time) {
  const auto us =
      std::chrono::duration_cast<std::chrono::microseconds>(time.time_since_epoch()).count();
  return {static_cast<std::uint32_t>(us / 1000000), static_cast<std::uint32_t>(us % 1000000)};
}

inline vrpn::TimeValue wall_time_now() { return to_time_value(std::chrono::system_clock::now()); }

}  // namespace quadtrack::mocap
