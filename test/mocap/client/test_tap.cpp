// The client's datagram tap and kernel receive timestamps.
#include <algorithm>
#include <asio/executor_work_guard.hpp>
#include <asio/post.hpp>
#include <catch2/catch.hpp>
#include <string>
#include <thread>
#include <vector>

#include "loopback.hpp"
#include "quadtrack/common/datagram_tap.hpp"

using namespace quadtrack;
using namespace std::chrono_literals;

namespace {

struct Seen {
  TapTransport transport;
  TapDirection direction;
  TapEndpoint source;
  TapEndpoint destination;
  TimePoint time;
  std::vector<std::uint8_t> bytes;
};

struct RecordingTap : DatagramTap {
  std::vector<Seen> seen;
  void on_datagram(const TapRecord& r) noexcept override {
    seen.push_back({r.transport, r.direction, r.source, r.destination, r.time,
                    std::vector<std::uint8_t>(r.payload.begin(), r.payload.end())});
  }
  std::size_t count(TapTransport t, TapDirection d) const {
    return static_cast<std::size_t>(std::count_if(seen.begin(), seen.end(), [&](const Seen& s) {
      return s.transport == t && s.direction == d;
    }));
  }
};

constexpr std::uint32_t kLoopback = 0x7f000001;

}  // namespace

TEST_CASE("client tap: reports - TCP both ways and requests - with the real endpoints") {
  loopback::quiet_logs();
  const bool tcp_only = GENERATE(false, true);
  INFO((tcp_only ? "tcp-only" : "call-back"));
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.set_pose_source(loopback::fixed_source(loopback::world_pose(1, 2, 3, 0)));
  server.start();
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), tcp_only));
  RecordingTap tap;
  client.set_tap(&tap);
  std::vector<std::pair<TimePoint, TimePoint>> pose_times;  // receive_time, callback time
  client.on_pose([&](std::size_t, const mocap::TrackedPose& pose) {
    pose_times.emplace_back(pose.receive_time, Clock::now());
  });
  const TimePoint started = Clock::now();
  client.start();
  REQUIRE(loopback::run_until(io, [&] { return client.counters().poses >= 20; }));
  const std::uint16_t udp_port = client.udp_port();
  client.stop();
  server.stop();

  CHECK(tap.count(TapTransport::kTcp, TapDirection::kIn) > 0);
  CHECK(tap.count(TapTransport::kTcp, TapDirection::kOut) > 0);
  const std::size_t udp_in = tap.count(TapTransport::kUdp, TapDirection::kIn);
  const std::size_t udp_out = tap.count(TapTransport::kUdp, TapDirection::kOut);
  const auto counters = client.counters();
  if (tcp_only) {
    CHECK(udp_in == 0);
    CHECK(udp_out == 0);
  } else {
    CHECK(udp_in == counters.datagrams);  // every report datagram
    CHECK(udp_out == counters.requests_sent);
    CHECK(udp_out >= 1);
  }
  std::uint64_t tcp_in_bytes = 0;
  for (const Seen& s : tap.seen) {
    CHECK(s.source.address == kLoopback);
    CHECK(s.destination.address == kLoopback);
    CHECK(s.source.port != 0);
    CHECK(s.destination.port != 0);
    CHECK_FALSE(s.bytes.empty());
    CHECK(s.time >= started);
    if (s.transport == TapTransport::kTcp) {
      // One link: every TCP record has the same pair of ports, mirrored by direction.
      const auto& first_tcp = *std::find_if(tap.seen.begin(), tap.seen.end(), [](const Seen& x) {
        return x.transport == TapTransport::kTcp;
      });
      const bool same = first_tcp.direction == s.direction;
      CHECK((same ? s.source.port : s.destination.port) == first_tcp.source.port);
      CHECK((same ? s.destination.port : s.source.port) == first_tcp.destination.port);
      if (s.direction == TapDirection::kIn) tcp_in_bytes += s.bytes.size();
      // TCP-only: the client dialled the server's port. (Call-back: the server dials.)
      if (tcp_only && s.direction == TapDirection::kIn) CHECK(s.source.port == server.port());
    }
    if (s.transport == TapTransport::kUdp && s.direction == TapDirection::kOut) {
      CHECK(s.destination.port == server.port());  // the call-back request
    }
    if (s.transport == TapTransport::kUdp && s.direction == TapDirection::kIn) {
      CHECK(s.destination.port == udp_port);  // the report socket
    }
  }
  CHECK(tcp_in_bytes == counters.bytes_tcp);
  // The first TCP bytes each way are the cookies ("vrpn: ver. 07.35").
  const auto first = std::find_if(tap.seen.begin(), tap.seen.end(), [](const Seen& s) {
    return s.transport == TapTransport::kTcp && s.direction == TapDirection::kOut;
  });
  REQUIRE(first != tap.seen.end());
  CHECK(std::string(first->bytes.begin(), first->bytes.begin() + 5) == "vrpn:");

  // A pose's receive time is never after the handler that saw it, nor before the start.
  REQUIRE_FALSE(pose_times.empty());
  for (const auto& [received, handled] : pose_times) {
    CHECK(received <= handled);
    CHECK(received >= started);
  }
}

TEST_CASE("client: a report read late keeps the kernel's receive time") {
  loopback::quiet_logs();
  // The server on its own thread keeps sending while the client's io_context is not run.
  asio::io_context server_io;
  sim::VrpnServer server(server_io, loopback::server_settings());
  server.set_pose_source(loopback::fixed_source(loopback::world_pose(0, 0, 1, 0)));
  server.start();
  auto work = asio::make_work_guard(server_io);
  std::thread server_thread([&] { server_io.run(); });

  asio::io_context io;
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), false));
  RecordingTap tap;
  client.set_tap(&tap);
  client.start();
  const bool linked = loopback::run_until(io, [&] { return client.counters().poses >= 5; });

  // Datagrams that arrive while nobody reads wait in the socket; read after
  // `resumed`, they must still carry a receive time before it.
  const std::size_t before = tap.seen.size();
  std::this_thread::sleep_for(300ms);
  const TimePoint resumed = Clock::now();
  loopback::run_for(io, 100ms);
  client.stop();
  asio::post(server_io, [&] { server.stop(); });
  work.reset();
  server_thread.join();

  REQUIRE(linked);
  std::size_t early = 0, late_read = 0;
  for (std::size_t i = before; i < tap.seen.size(); ++i) {
    const Seen& s = tap.seen[i];
    if (s.transport != TapTransport::kUdp || s.direction != TapDirection::kIn) continue;
    ++late_read;
    if (s.time < resumed) ++early;
  }
  INFO("UDP reports read after the pause: " << late_read << ", stamped before it: " << early);
  CHECK(early > 0);
}
