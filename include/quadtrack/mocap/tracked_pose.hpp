// What the VRPN client delivers: one pose of a subscribed tracker sensor in
// the world frame, and how fresh it is. Pure (no sockets), so that the
// daemon's core reads poses without depending on the client's Asio.
#pragma once

#include <array>
#include <cstdint>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/mocap/vrpn_message.hpp"

namespace quadtrack::mocap {

// One pose of a subscribed tracker sensor, in the world frame W.
struct TrackedPose {
  std::array<double, 3> position{0, 0, 0};        // m, in W
  std::array<double, 4> orientation{0, 0, 0, 1};  // x, y, z, w; body in W, w >= 0
  double yaw = 0;                                 // rad, (-pi, pi], counter-clockwise about z
  std::int32_t sensor = 0;
  vrpn::Channel channel = vrpn::Channel::kUdp;  // how it arrived
  vrpn::TimeValue server_time;                  // the header's time: the server's clock
  TimePoint receive_time{};                     // monotonic clock when it was read
  double rate_hz = 0;          // measured report rate of this subscription (0 until known)
  std::uint64_t sequence = 0;  // 1, 2, ... per subscription since construction
};

struct PoseStatus {
  bool valid = false;  // a pose has arrived
  bool stale = true;   // none, or older than stale_ms
  double age_s = 0;    // now - receive_time
  double rate_hz = 0;
};

}  // namespace quadtrack::mocap
