// The client against the project's own VRPN server over loopback, in both
// connection modes: poses, channels, restart, sensors, several trackers,
// frame conversion end to end, rates and staleness.
#include <catch2/catch.hpp>
#include <cstdio>
#include <set>
#include <thread>

#include "loopback.hpp"

using namespace quadtrack;
using loopback::run_until;

namespace {

bool has_pose(const mocap::VrpnClient& client, std::size_t index = 0) {
  mocap::TrackedPose pose;
  return client.latest(index, pose);
}

void check_pose(const mocap::TrackedPose& pose, double x, double y, double z, double yaw) {
  CHECK(pose.position[0] == Approx(x).margin(1e-12));
  CHECK(pose.position[1] == Approx(y).margin(1e-12));
  CHECK(pose.position[2] == Approx(z).margin(1e-12));
  CHECK(pose.yaw == Approx(yaw).margin(1e-12));
  CHECK(pose.orientation[3] >= 0);
}

}  // namespace

TEST_CASE("call-back mode: reports arrive over UDP") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  bool tracked = true;  // false: the body leaves the cameras' view and the reports stop
  server.set_pose_source([&](std::int32_t) {
    return tracked ? std::optional(loopback::world_pose(1.5, -2.25, 0.75, 0.6)) : std::nullopt;
  });
  server.start();
  REQUIRE(server.port() != 0);
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), false));
  client.start();

  REQUIRE(run_until(io, [&] { return client.counters().udp_messages >= 20; }));
  CHECK(client.state() == mocap::LinkState::kLinked);
  mocap::TrackedPose pose;
  REQUIRE(client.latest(0, pose));
  check_pose(pose, 1.5, -2.25, 0.75, 0.6);
  CHECK(pose.channel == mocap::vrpn::Channel::kUdp);
  CHECK(pose.sensor == 0);
  CHECK(pose.sequence >= 20);
  CHECK(pose.server_time.sec > 1600000000u);  // the server's wall clock
  CHECK(pose.receive_time <= quadtrack::Clock::now());

  const auto c = client.counters();
  CHECK(c.requests_sent >= 1);
  CHECK(c.links == 1);
  CHECK(c.reconnects == 0);
  CHECK(c.rejected_total() == 0);
  CHECK(c.udp_lost == 0);
  CHECK(client.tcp_listen_port() != 0);
  CHECK(client.udp_port() != 0);
  const auto s = server.counters();
  CHECK(s.links == 1);
  CHECK(s.links_tcp_only == 0);
  CHECK(s.reports_udp >= 20);
  CHECK(s.rejected.total() == 0);
  CHECK(server.link_count() == 1);

  // Once the reports stop and the last datagrams have landed, the client has
  // read exactly the datagrams and reports the server sent: each counted once.
  tracked = false;
  REQUIRE(run_until(
      io, [&] { return client.counters().udp_messages == server.counters().reports_udp; }));
  loopback::run_for(io, std::chrono::milliseconds(50));  // nothing more is on its way
  const auto after = client.counters();
  CHECK(after.udp_messages == server.counters().reports_udp);
  CHECK(after.datagrams == server.counters().datagrams);
  CHECK(after.datagrams >= 20);
}

TEST_CASE("tcp-only mode: everything arrives over the one TCP stream") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.set_pose_source(loopback::fixed_source(loopback::world_pose(-3.0, 0.5, 1.25, -2.5)));
  server.start();
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), true));
  client.start();

  REQUIRE(run_until(io, [&] { return client.counters().poses >= 20; }));
  mocap::TrackedPose pose;
  REQUIRE(client.latest(0, pose));
  check_pose(pose, -3.0, 0.5, 1.25, -2.5);
  CHECK(pose.channel == mocap::vrpn::Channel::kTcp);
  const auto c = client.counters();
  CHECK(c.udp_messages == 0);
  CHECK(c.requests_sent == 0);
  CHECK(c.links == 1);
  CHECK(client.udp_port() == 0);
  const auto s = server.counters();
  CHECK(s.links_tcp_only == 1);
  CHECK(s.reports_udp == 0);
  CHECK(s.reports_tcp >= 20);
}

TEST_CASE("the client reconnects after a server restart and poses resume") {
  loopback::quiet_logs();
  const bool tcp_only = GENERATE(false, true);
  INFO((tcp_only ? "tcp-only" : "call-back"));
  asio::io_context io;
  auto server = std::make_unique<sim::VrpnServer>(io, loopback::server_settings());
  server->set_pose_source(loopback::fixed_source(loopback::world_pose(1, 1, 1, 0)));
  server->start();
  const std::uint16_t port = server->port();
  mocap::VrpnClient client(io, loopback::client_settings(port, tcp_only));
  client.start();
  REQUIRE(run_until(io, [&] { return client.counters().poses >= 5; }));

  server.reset();  // the server goes away: TCP closes
  REQUIRE(run_until(io, [&] { return client.state() != mocap::LinkState::kLinked; }));
  // Let the client fail at least once against the missing server.
  loopback::run_for(io, std::chrono::milliseconds(150));
  CHECK(client.state() != mocap::LinkState::kLinked);

  server = std::make_unique<sim::VrpnServer>(io, loopback::server_settings(port));
  server->set_pose_source(loopback::fixed_source(loopback::world_pose(5, 6, 7, 1)));
  server->start();
  mocap::TrackedPose pose;
  REQUIRE(run_until(io, [&] { return client.latest(0, pose) && pose.position[0] == 5.0; }));
  check_pose(pose, 5, 6, 7, 1);
  const auto c = client.counters();
  CHECK(c.links == 2);
  CHECK(c.reconnects == 1);
  CHECK(c.drop(mocap::DropReason::kClosed) >= 1);
  if (tcp_only) {
    CHECK(c.drop(mocap::DropReason::kConnectFailed) >= 1);  // refused while the server was down
  } else {
    CHECK(c.requests_sent >= 2);  // requests repeated until called back
  }
}

TEST_CASE("the client reconnects when the server drops the link") {
  loopback::quiet_logs();
  const bool tcp_only = GENERATE(false, true);
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.start();
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), tcp_only));
  client.start();
  REQUIRE(run_until(io, [&] { return client.counters().poses >= 5; }));
  const auto before = client.counters().poses;
  server.drop_links();
  CHECK(server.link_count() == 0);
  REQUIRE(run_until(io, [&] {
    return client.counters().reconnects == 1 && client.counters().poses >= before + 5;
  }));
  CHECK(server.counters().links == 2);
}

TEST_CASE("an ICMP rejection of the client's UDP port drops the link and the client reconnects") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.set_pose_source(loopback::fixed_source(loopback::world_pose(2.0, -1.0, 0.5, -0.75)));
  server.start();
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), false));
  client.start();
  REQUIRE(run_until(io, [&] { return client.counters().udp_messages >= 5; }));
  REQUIRE(client.inject_udp_unreachable());
  const auto before = client.counters();
  CHECK(before.links == 1);
  CHECK(client.udp_port() == 0);
  CHECK(client.state() == mocap::LinkState::kLinked);  // TCP is still up
  CHECK_FALSE(client.inject_udp_unreachable());        // nothing left to close

  // The server's next datagram meets the closed port, the kernel answers with
  // ICMP port-unreachable, and the server's following send fails: it drops
  // the whole link, and the client sees TCP close.
  REQUIRE(run_until(io, [&] { return server.counters().drops_udp_error == 1; }));
  REQUIRE(run_until(io, [&] { return client.counters().drop(mocap::DropReason::kClosed) == 1; }));

  // The client calls again, announces a fresh UDP socket, and poses resume over UDP.
  REQUIRE(run_until(io, [&] {
    const auto c = client.counters();
    return c.reconnects == 1 && c.udp_messages >= before.udp_messages + 5;
  }));
  CHECK(client.state() == mocap::LinkState::kLinked);
  CHECK(client.udp_port() != 0);
  mocap::TrackedPose pose;
  REQUIRE(client.latest(0, pose));
  check_pose(pose, 2.0, -1.0, 0.5, -0.75);
  CHECK(pose.channel == mocap::vrpn::Channel::kUdp);
  CHECK(pose.sequence > before.poses);
  const auto after = client.counters();
  CHECK(after.links == 2);
  CHECK(after.rejected_total() == 0);
  const auto s = server.counters();
  CHECK(s.links == 2);
  CHECK(s.drops_udp_error == 1);  // one rejection, one drop: the new link is steady
  CHECK(server.link_count() == 1);
}

TEST_CASE("a 3-sensor tracker: each sensor is selected on its own") {
  loopback::quiet_logs();
  const bool tcp_only = GENERATE(false, true);
  asio::io_context io;
  auto settings = loopback::server_settings();
  settings.trackers = {{"drone1", 3}};
  sim::VrpnServer server(io, settings);
  server.set_pose_source([](std::int32_t sensor) {
    return std::optional(loopback::world_pose(sensor + 1.0, -sensor, 0.5 * sensor, 0.1 * sensor));
  });
  server.start();
  auto client_settings = loopback::client_settings(server.port(), tcp_only);
  client_settings.subscriptions = {{"drone1", 2}, {"drone1", 0}, {"drone1", 1}};
  mocap::VrpnClient client(io, client_settings);
  client.start();
  REQUIRE(run_until(
      io, [&] { return has_pose(client, 0) && has_pose(client, 1) && has_pose(client, 2); }));
  const std::int32_t sensors[] = {2, 0, 1};
  for (std::size_t i = 0; i < 3; ++i) {
    mocap::TrackedPose pose;
    REQUIRE(client.latest(i, pose));
    const int s = sensors[i];
    CHECK(pose.sensor == s);
    check_pose(pose, s + 1.0, -s, 0.5 * s, 0.1 * s);
  }
  CHECK(client.counters().reports_ignored == 0);

  // A client that reads sensor 1 only ignores the other two.
  auto one = loopback::client_settings(server.port(), tcp_only, "drone1", 1);
  mocap::VrpnClient single(io, one);
  single.start();
  REQUIRE(run_until(io, [&] { return single.counters().poses >= 10; }));
  mocap::TrackedPose pose;
  REQUIRE(single.latest(0, pose));
  check_pose(pose, 2.0, -1.0, 0.5, 0.1);
  CHECK(single.counters().reports_ignored >= 10);
  // What it ignored is listed by name and sensor (for the daemon's warning).
  const mocap::IgnoredTrackers ignored = single.ignored_trackers();
  REQUIRE(ignored.count == 2);
  CHECK_FALSE(ignored.more);
  std::set<std::pair<std::string, std::int32_t>> seen;
  for (std::size_t i = 0; i < ignored.count; ++i)
    seen.emplace(ignored.entries[i].name, ignored.entries[i].sensor);
  CHECK(seen == std::set<std::pair<std::string, std::int32_t>>{{"drone1", 0}, {"drone1", 2}});
  CHECK(client.ignored_trackers().count == 0);
}

TEST_CASE("two trackers on one server - read by one client") {
  loopback::quiet_logs();
  const bool tcp_only = GENERATE(false, true);
  asio::io_context io;
  auto settings = loopback::server_settings();
  settings.trackers = {{"drone1", 1}, {"target", 1}};
  sim::VrpnServer server(io, settings);
  REQUIRE(server.set_pose_source("drone1",
                                 loopback::fixed_source(loopback::world_pose(1, 2, 3, 0.25))));
  REQUIRE(server.set_pose_source("target",
                                 loopback::fixed_source(loopback::world_pose(-4, -5, 0, -1))));
  CHECK_FALSE(
      server.set_pose_source("nobody", loopback::fixed_source(loopback::world_pose(0, 0, 0, 0))));
  server.start();
  auto client_settings = loopback::client_settings(server.port(), tcp_only);
  client_settings.subscriptions = {{"target", 0}, {"drone1", 0}};
  mocap::VrpnClient client(io, client_settings);
  client.start();
  REQUIRE(run_until(io, [&] { return has_pose(client, 0) && has_pose(client, 1); }));
  mocap::TrackedPose target, drone;
  REQUIRE(client.latest(0, target));
  REQUIRE(client.latest(1, drone));
  check_pose(target, -4, -5, 0, -1);
  check_pose(drone, 1, 2, 3, 0.25);
}

TEST_CASE("frame conversion end to end: a Y-up server - a world z-up pose") {
  loopback::quiet_logs();
  asio::io_context io;
  mocap::FrameSettings frame;
  frame.up_axis = mocap::UpAxis::kY;
  frame.rotation_rpy_rad = {0, 0, 0.5};
  frame.offset_m = {1.0, -2.0, 0.0};
  auto settings = loopback::server_settings();
  settings.frame = frame;
  sim::VrpnServer server(io, settings);
  // Yaw 3.0 rad: past +-pi/2, where a sign slip in the quaternion would show.
  server.set_pose_source(loopback::fixed_source(loopback::world_pose(0.5, 1.5, 2.0, 3.0)));
  server.start();

  auto converted_settings = loopback::client_settings(server.port(), false);
  converted_settings.frame = frame;
  mocap::VrpnClient converted(io, converted_settings);
  // A client that takes the axes as they are sees the raw Y-up numbers.
  mocap::VrpnClient raw(io, loopback::client_settings(server.port(), false));
  converted.start();
  raw.start();
  REQUIRE(run_until(io, [&] { return has_pose(converted) && has_pose(raw); }));

  mocap::TrackedPose world;
  REQUIRE(converted.latest(0, world));
  check_pose(world, 0.5, 1.5, 2.0, 3.0);

  mocap::TrackedPose mocap_frame;
  REQUIRE(raw.latest(0, mocap_frame));
  // mocap = Rup^-1 * Rz(-0.5) * (world - offset): height 2.0 is on the mocap y axis.
  const Eigen::Vector3d shifted = Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitZ()) *
                                  Eigen::Vector3d(0.5 - 1.0, 1.5 + 2.0, 2.0);
  CHECK(mocap_frame.position[0] == Approx(shifted.x()).margin(1e-12));
  CHECK(mocap_frame.position[1] == Approx(2.0).margin(1e-12));
  CHECK(mocap_frame.position[2] == Approx(-shifted.y()).margin(1e-12));
}

TEST_CASE("the rate and the staleness of poses are measured") {
  loopback::quiet_logs();
  asio::io_context io;
  auto settings = loopback::server_settings();
  settings.rate_hz = 100;
  auto server = std::make_unique<sim::VrpnServer>(io, settings);
  server->start();
  auto client_settings = loopback::client_settings(server->port(), false);
  client_settings.stale_ms = 50;
  mocap::VrpnClient client(io, client_settings);
  CHECK_FALSE(client.status(0).valid);
  CHECK(client.status(0).stale);
  client.start();
  REQUIRE(run_until(io, [&] { return client.counters().poses >= 30; }));
  mocap::TrackedPose pose;
  REQUIRE(client.latest(0, pose));
  // Over the network the rate is a measurement of this machine, printed only;
  // the estimator itself is tested on injected timestamps (test_report_rate.cpp).
  CHECK(pose.rate_hz > 0);
  std::printf("measured report rate over loopback: %.1f Hz (server at 100 Hz)\n", pose.rate_hz);
  // The io_context is not running here, so `pose` is the newest pose: its
  // status at explicit times is exact.
  const auto fresh = client.status(0, pose.receive_time + std::chrono::milliseconds(10));
  CHECK(fresh.valid);
  CHECK_FALSE(fresh.stale);
  CHECK(fresh.age_s == Approx(0.010).margin(1e-9));
  CHECK(fresh.rate_hz == pose.rate_hz);
  const auto late = client.status(0, pose.receive_time + std::chrono::milliseconds(80));
  CHECK(late.valid);
  CHECK(late.stale);
  // Without a server the pose goes stale on its own.
  server.reset();
  REQUIRE(run_until(io, [&] { return client.status(0).stale; }));
  CHECK(client.status(0).valid);
}

TEST_CASE("latest() can be read from another thread while the io thread writes") {
  loopback::quiet_logs();
  asio::io_context io;
  sim::VrpnServer server(io, loopback::server_settings());
  server.set_pose_source(loopback::fixed_source(loopback::world_pose(0.25, 0.5, 0.75, 1.0)));
  server.start();
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), false));
  client.start();
  auto guard = asio::make_work_guard(io);
  std::thread network([&] { io.run_for(std::chrono::seconds(5)); });
  std::uint64_t reads = 0, wrong = 0, last_sequence = 0, backwards = 0;
  const auto deadline = quadtrack::Clock::now() + std::chrono::seconds(4);
  while (last_sequence < 50 && quadtrack::Clock::now() < deadline) {
    mocap::TrackedPose pose;
    if (!client.latest(0, pose)) continue;
    ++reads;
    if (pose.position[0] != 0.25 || pose.position[2] != 0.75) ++wrong;
    if (pose.sequence < last_sequence) ++backwards;
    last_sequence = pose.sequence;
  }
  io.stop();
  network.join();
  CHECK(last_sequence >= 50);
  CHECK(reads > 0);
  CHECK(wrong == 0);
  CHECK(backwards == 0);
}

TEST_CASE("server noise - dropouts and untracked sensors") {
  loopback::quiet_logs();
  asio::io_context io;
  auto settings = loopback::server_settings();
  settings.trackers = {{"drone1", 2}};
  settings.position_noise_m = 0.01;
  settings.dropout_probability = 0.2;
  settings.dropout_cycles = 3;
  settings.noise_seed = 7;
  sim::VrpnServer server(io, settings);
  server.set_pose_source([](std::int32_t sensor) {
    // Sensor 1 is never seen by the cameras.
    return sensor == 1 ? std::nullopt : std::optional(loopback::world_pose(1.0, 2.0, 3.0, 0.0));
  });
  server.start();
  auto client_settings = loopback::client_settings(server.port(), false);
  client_settings.subscriptions = {{"drone1", 0}, {"drone1", 1}};
  mocap::VrpnClient client(io, client_settings);
  std::vector<double> xs;
  client.on_pose([&](std::size_t index, const mocap::TrackedPose& pose) {
    if (index == 0) xs.push_back(pose.position[0]);
  });
  client.start();
  REQUIRE(run_until(io, [&] { return xs.size() >= 300; }));
  CHECK_FALSE(has_pose(client, 1));

  double mean = 0;
  for (const double x : xs) mean += x;
  mean /= static_cast<double>(xs.size());
  double variance = 0;
  for (const double x : xs) variance += (x - mean) * (x - mean);
  const double sigma = std::sqrt(variance / static_cast<double>(xs.size() - 1));
  // 300+ samples of N(1, 0.01): the mean within 5 sigma/sqrt(n), sigma within 30 %.
  CHECK(mean == Approx(1.0).margin(5 * 0.01 / std::sqrt(300.0)));
  CHECK(sigma == Approx(0.01).epsilon(0.3));

  const auto s = server.counters();
  CHECK(s.dropped_reports > 0);
  // Dropouts are reports never sent (as a body out of view), not network loss.
  CHECK(client.counters().udp_lost == 0);
  CHECK(client.counters().reports_ignored == 0);
}

TEST_CASE("a quaternion sent with w < 0 gives the same pose") {
  loopback::quiet_logs();
  asio::io_context io;
  auto flipped = loopback::world_pose(0.1, 0.2, 0.3, 2.0);
  flipped.orientation.coeffs() *= -1.0;  // the same rotation, as VRPN may send it
  // What goes on the wire (the server's own conversion): w really is negative.
  REQUIRE(sim::WorldToMocap().convert(flipped, 0).quat[3] < -0.5);
  sim::VrpnServer server(io, loopback::server_settings());
  server.set_pose_source(loopback::fixed_source(flipped));
  server.start();
  mocap::VrpnClient client(io, loopback::client_settings(server.port(), true));
  client.start();
  REQUIRE(run_until(io, [&] { return has_pose(client); }));
  mocap::TrackedPose pose;
  REQUIRE(client.latest(0, pose));
  check_pose(pose, 0.1, 0.2, 0.3, 2.0);
  CHECK(pose.orientation[2] == Approx(std::sin(1.0)).margin(1e-12));
}
