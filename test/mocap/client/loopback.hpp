// Helpers for the client/server loopback tests: one io_context run from the
// test thread until a condition holds (bounded), settings on ephemeral
// loopback ports with short timers, and fixed world poses.
#pragma once

#include <spdlog/spdlog.h>

#include <asio/io_context.hpp>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/mocap/client/vrpn_client.hpp"
#include "quadtrack/sim/mocap/vrpn_server.hpp"
#include "quadtrack/sim/mocap/vrpn_server_frame.hpp"

namespace loopback {

using namespace std::chrono_literals;

// Runs `io` until `done()` or the deadline; returns done().
template <typename Done>
bool run_until(asio::io_context& io, Done done, std::chrono::milliseconds timeout = 5000ms) {
  const auto deadline = quadtrack::Clock::now() + timeout;
  while (!done()) {
    if (quadtrack::Clock::now() > deadline) return false;
    if (io.stopped()) io.restart();
    io.run_for(2ms);
  }
  return true;
}

// Runs `io` for a while whatever happens (to let traffic that must NOT arrive have its chance).
inline void run_for(asio::io_context& io, std::chrono::milliseconds duration) {
  const auto deadline = quadtrack::Clock::now() + duration;
  while (quadtrack::Clock::now() < deadline) {
    if (io.stopped()) io.restart();
    io.run_for(2ms);
  }
}

inline void quiet_logs() { spdlog::set_level(spdlog::level::err); }

inline quadtrack::sim::VrpnServerSettings server_settings(std::uint16_t port = 0) {
  quadtrack::sim::VrpnServerSettings s;
  s.address = "127.0.0.1";
  s.port = port;
  s.rate_hz = 200;  // more reports per test second; no assertion depends on it
  return s;
}

// `tracker@127.0.0.1:port` or `tracker@tcp://127.0.0.1:port`, with quick retries.
inline quadtrack::mocap::ClientSettings client_settings(std::uint16_t port, bool tcp_only,
                                                        const std::string& tracker = "drone1",
                                                        std::int32_t sensor = 0) {
  quadtrack::mocap::ClientSettings s;
  const std::string text =
      tracker + (tcp_only ? "@tcp://127.0.0.1:" : "@127.0.0.1:") + std::to_string(port);
  s.server = quadtrack::mocap::parse_tracker_address(text).address;
  s.subscriptions = {{tracker, sensor}};
  s.request_interval_ms = 50;
  s.reconnect_initial_ms = 10;
  s.reconnect_max_ms = 100;
  s.handshake_timeout_ms = 1000;
  s.ping_interval_ms = 200;
  return s;
}

inline quadtrack::mocap::WorldPose world_pose(double x, double y, double z, double yaw) {
  return quadtrack::sim::level_pose({x, y, z}, yaw);
}

inline quadtrack::sim::MocapPoseSource fixed_source(const quadtrack::mocap::WorldPose& pose) {
  return [pose](std::int32_t) { return std::optional<quadtrack::mocap::WorldPose>(pose); };
}

}  // namespace loopback
