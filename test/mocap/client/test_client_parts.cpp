// The client's parts that need no socket: tracker names, back-off, the
// latest-value slot (common/), settings from config, and the server's world -> mocap
// frame (the inverse of the codec's conversion).
#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>
#include <thread>

#include "quadtrack/common/latest_value.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/mocap/client/backoff.hpp"
#include "quadtrack/mocap/client_settings.hpp"
#include "quadtrack/mocap/tcp_write_queue.hpp"
#include "quadtrack/mocap/tracker_address.hpp"
#include "quadtrack/sim/mocap/vrpn_server_frame.hpp"
#include "quadtrack/sim/mocap/vrpn_server_settings.hpp"

using namespace quadtrack;
using mocap::ConnectionMode;
using mocap::parse_tracker_address;

TEST_CASE("tracker names are parsed as VRPN users write them") {
  auto r = parse_tracker_address("drone1@127.0.0.1:3883");
  REQUIRE(r.ok());
  CHECK(r.address.name == "drone1");
  CHECK(r.address.host == "127.0.0.1");
  CHECK(r.address.port == 3883);
  CHECK(r.address.mode == ConnectionMode::kCallback);

  r = parse_tracker_address("RigidBody 2@mocap-pc");  // spaces are legal in Motive names
  REQUIRE(r.ok());
  CHECK(r.address.name == "RigidBody 2");
  CHECK(r.address.host == "mocap-pc");
  CHECK(r.address.port == 3883);

  r = parse_tracker_address("drone1@tcp://10.0.0.5:4000");
  REQUIRE(r.ok());
  CHECK(r.address.mode == ConnectionMode::kTcpOnly);
  CHECK(r.address.host == "10.0.0.5");
  CHECK(r.address.port == 4000);
  CHECK(r.address.to_string() == "drone1@tcp://10.0.0.5:4000");

  r = parse_tracker_address("drone1@tcp:127.0.0.1:3884");
  REQUIRE(r.ok());
  CHECK(r.address.mode == ConnectionMode::kTcpOnly);
  CHECK(r.address.port == 3884);

  r = parse_tracker_address("drone1@x-vrpn://127.0.0.1");
  REQUIRE(r.ok());
  CHECK(r.address.mode == ConnectionMode::kCallback);
  CHECK(r.address.to_string() == "drone1@127.0.0.1:3883");
}

TEST_CASE("bad tracker names are refused with a reason") {
  CHECK_THAT(parse_tracker_address("drone1").error, Catch::Contains("name@host"));
  CHECK_THAT(parse_tracker_address("@host").error, Catch::Contains("empty tracker name"));
  CHECK_THAT(parse_tracker_address("d@").error, Catch::Contains("empty host"));
  CHECK_THAT(parse_tracker_address("d@host:0").error, Catch::Contains("1..65535"));
  CHECK_THAT(parse_tracker_address("d@host:65536").error, Catch::Contains("1..65535"));
  CHECK_THAT(parse_tracker_address("d@host:12a").error, Catch::Contains("1..65535"));
  CHECK_THAT(parse_tracker_address("d@host:").error, Catch::Contains("1..65535"));
  CHECK_THAT(parse_tracker_address("d@mpi://host").error, Catch::Contains("scheme"));
  CHECK_THAT(parse_tracker_address("d@ho st").error, Catch::Contains("invalid character"));
  CHECK_THAT(parse_tracker_address(std::string(100, 'n') + "@h").error,
             Catch::Contains("99 bytes"));
}

TEST_CASE("a subscription takes the reports of its tracker and its sensor only") {
  const mocap::Subscription sub{"drone1", 2};
  CHECK(sub.matches("drone1", 2));
  CHECK_FALSE(sub.matches("drone1", 0));  // another sensor of the same rigid body
  CHECK_FALSE(sub.matches("drone1", 1));
  CHECK_FALSE(sub.matches("drone1", -2));
  CHECK_FALSE(sub.matches("drone2", 2));  // another body's sensor 2
  CHECK_FALSE(sub.matches("drone", 2));   // a prefix is another name
  CHECK_FALSE(sub.matches("drone1 ", 2));
  CHECK_FALSE(sub.matches("", 2));
  const mocap::Subscription first{"target", 0};
  CHECK(first.matches("target", 0));
  CHECK_FALSE(first.matches("target", 2));
}

TEST_CASE("back-off doubles up to its ceiling and starts over after reset") {
  using std::chrono::milliseconds;
  mocap::Backoff backoff(milliseconds(100), milliseconds(700));
  CHECK(backoff.next() == milliseconds(100));
  CHECK(backoff.next() == milliseconds(200));
  CHECK(backoff.next() == milliseconds(400));
  CHECK(backoff.next() == milliseconds(700));
  CHECK(backoff.next() == milliseconds(700));
  backoff.reset();
  CHECK(backoff.next() == milliseconds(100));
}

namespace {
struct Sample {
  std::uint64_t a = 0, b = 0, c = 0;
  double d = 0;
};
}  // namespace

TEST_CASE("the latest-value slot never yields a torn value") {
  LatestValue<Sample> slot;  // the shared slot, as the client uses it
  Sample out;
  CHECK_FALSE(slot.load(out));
  constexpr std::uint64_t kStores = 200000;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t k = 1; k <= kStores; ++k) {
      slot.store(Sample{k, 2 * k, 3 * k, static_cast<double>(k)});
    }
    done = true;
  });
  std::uint64_t torn = 0, reads = 0, last = 0, backwards = 0;
  while (!done.load() || reads == 0) {
    if (!slot.load(out)) continue;
    ++reads;
    if (out.b != 2 * out.a || out.c != 3 * out.a || out.d != static_cast<double>(out.a)) ++torn;
    if (out.a < last) ++backwards;
    last = out.a;
  }
  writer.join();
  CHECK(torn == 0);
  CHECK(backwards == 0);
  REQUIRE(slot.load(out));
  CHECK(out.a == kStores);
  CHECK(slot.stores() == kStores);
}

TEST_CASE("client settings come from the mocap section") {
  auto cfg = config::Config::from_string(R"(
mocap:
  tracker: body7@tcp://127.0.0.1:4001
  sensor: 2
  extra_trackers: [{name: target, sensor: 1}, wand]
  frame: {up_axis: y, rotation_rpy_deg: [0, 0, 90], offset_m: [1, 2, 0]}
  local_tcp_port: 5000
  request_interval_ms: 500
  reconnect_initial_ms: 50
  reconnect_max_ms: 800
  link_timeout_ms: 0
  stale_ms: 40
)");
  const auto s = mocap::ClientSettings::from_config(cfg, "mocap");
  CHECK(s.server.name == "body7");
  CHECK(s.server.mode == ConnectionMode::kTcpOnly);
  CHECK(s.server.port == 4001);
  REQUIRE(s.subscriptions.size() == 3);
  CHECK(s.subscriptions[0].tracker == "body7");
  CHECK(s.subscriptions[0].sensor == 2);
  CHECK(s.subscriptions[1].tracker == "target");
  CHECK(s.subscriptions[1].sensor == 1);
  CHECK(s.subscriptions[2].tracker == "wand");
  CHECK(s.subscriptions[2].sensor == 0);
  CHECK(s.frame.up_axis == mocap::UpAxis::kY);
  CHECK(s.frame.rotation_rpy_rad.z() == Approx(std::numbers::pi / 2));
  CHECK(s.frame.offset_m.y() == 2.0);
  CHECK(s.local_tcp_port == 5000);
  CHECK(s.request_interval_ms == 500);
  CHECK(s.reconnect_initial_ms == 50);
  CHECK(s.reconnect_max_ms == 800);
  CHECK(s.link_timeout_ms == 0);
  CHECK(s.stale_ms == 40);
  CHECK(cfg.unread_keys("mocap").empty());

  const auto defaults = mocap::ClientSettings::from_config(config::Config(), "mocap");
  CHECK(defaults.server.to_string() == "drone1@127.0.0.1:3883");
  CHECK(defaults.server.mode == ConnectionMode::kCallback);
  REQUIRE(defaults.subscriptions.size() == 1);
  CHECK(defaults.subscriptions[0].tracker == "drone1");
}

TEST_CASE("bad client settings name the key") {
  const auto fails = [](const std::string& yaml) {
    try {
      mocap::ClientSettings::from_config(config::Config::from_string(yaml), "mocap");
    } catch (const config::ConfigError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(fails("mocap: {tracker: drone1}"), Catch::StartsWith("mocap.tracker: 'drone1'"));
  CHECK_THAT(fails("mocap: {sensor: -1}"), Catch::StartsWith("mocap.sensor: -1 is out of range"));
  CHECK_THAT(fails("mocap: {extra_trackers: [{name: a, sensr: 1}]}"),
             Catch::StartsWith("mocap.extra_trackers[0].sensr: unknown key"));
  CHECK_THAT(fails("mocap: {extra_trackers: [{name: a, sensor: x}]}"),
             Catch::StartsWith("mocap.extra_trackers[0].sensor"));
  CHECK_THAT(fails("mocap: {local_address: host.example}"),
             Catch::StartsWith("mocap.local_address: 'host.example' is not an IPv4 address"));
  CHECK_THAT(fails("mocap: {reconnect_initial_ms: 500, reconnect_max_ms: 100}"),
             Catch::StartsWith("mocap.reconnect_max_ms: 100 is out of range [500"));
  CHECK_THAT(fails("mocap: {frame: {up_axis: x}}"), Catch::StartsWith("mocap.frame.up_axis"));
}

TEST_CASE("server settings come from sim.vrpn") {
  auto cfg = config::Config::from_string(R"(
sim:
  vrpn:
    address: 127.0.0.1
    port: 0
    rate_hz: 120
    trackers: [{name: drone1, sensors: 3}, target]
    frame: {up_axis: y}
    position_noise_m: 0.001
    dropout_probability: 0.1
    dropout_cycles: 5
)");
  const auto s = sim::VrpnServerSettings::from_config(cfg, "sim.vrpn");
  CHECK(s.port == 0);
  CHECK(s.rate_hz == 120);
  REQUIRE(s.trackers.size() == 2);
  CHECK(s.trackers[0].name == "drone1");
  CHECK(s.trackers[0].sensors == 3);
  CHECK(s.trackers[1].name == "target");
  CHECK(s.trackers[1].sensors == 1);
  CHECK(s.frame.up_axis == mocap::UpAxis::kY);
  CHECK(s.position_noise_m == 0.001);
  CHECK(s.dropout_cycles == 5);
  CHECK(cfg.unread_keys("sim.vrpn").empty());

  const auto fails = [](const std::string& yaml) {
    try {
      sim::VrpnServerSettings::from_config(config::Config::from_string(yaml), "sim.vrpn");
    } catch (const config::ConfigError& error) {
      return std::string(error.what());
    }
    return std::string("no error");
  };
  CHECK_THAT(fails("sim: {vrpn: {trackers: [a, a]}}"),
             Catch::StartsWith("sim.vrpn.trackers[1].name: 'a' is repeated"));
  CHECK_THAT(fails("sim: {vrpn: {trackers: [{name: a, sensors: 0}]}}"),
             Catch::StartsWith("sim.vrpn.trackers[0].sensors: 0 is out of range"));
  CHECK_THAT(fails("sim: {vrpn: {rate_hz: 0}}"), Catch::StartsWith("sim.vrpn.rate_hz"));
  CHECK_THAT(fails("sim: {vrpn: {address: localhost}}"),
             Catch::StartsWith("sim.vrpn.address: 'localhost' is not an IPv4 address"));
}

TEST_CASE("the server's world -> mocap frame inverts the client's conversion") {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    mocap::FrameSettings frame;
    frame.up_axis = trial % 2 == 0 ? mocap::UpAxis::kY : mocap::UpAxis::kZ;
    frame.rotation_rpy_rad = trial % 4 < 2
                                 ? Eigen::Vector3d::Zero()
                                 : Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 3 * u(rng));
    frame.offset_m = Eigen::Vector3d(5 * u(rng), 5 * u(rng), u(rng));
    mocap::WorldPose world;
    world.position = Eigen::Vector3d(10 * u(rng), 10 * u(rng), 3 * u(rng));
    world.orientation = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    const sim::WorldToMocap to_mocap(frame);
    const auto report = to_mocap.convert(world, 3);
    CHECK(report.sensor == 3);
    mocap::WorldPose back;
    REQUIRE(mocap::FrameConverter(frame).to_world(report, back));
    CHECK((back.position - world.position).norm() < 1e-9);
    // Same rotation: q and -q are the same orientation.
    CHECK(std::abs(std::abs(back.orientation.dot(world.orientation)) - 1.0) < 1e-12);
  }
}

TEST_CASE("a Y-up server publishes world up on the mocap y axis") {
  mocap::FrameSettings y_up;
  y_up.up_axis = mocap::UpAxis::kY;
  mocap::WorldPose world;
  world.position = {1.0, 2.0, 3.0};  // x forward, y left, z up
  const auto report = sim::WorldToMocap(y_up).convert(world, 0);
  CHECK(report.pos[0] == Approx(1.0));
  CHECK(report.pos[1] == Approx(3.0));   // up
  CHECK(report.pos[2] == Approx(-2.0));  // mocap z = -world y
}

TEST_CASE("the shipped configs' mocap and sim.vrpn sections parse - with no unknown key") {
  for (const char* name : {"default.yaml", "sim.yaml"}) {
    INFO(name);
    const auto cfg =
        config::Config::from_file(std::string(QUADTRACK_SOURCE_DIR) + "/config/" + name);
    const auto client = mocap::ClientSettings::from_config(cfg, "mocap");
    const auto server = sim::VrpnServerSettings::from_config(cfg, "sim.vrpn");
    CHECK(cfg.unread_keys("mocap").empty());
    CHECK(cfg.unread_keys("sim.vrpn").empty());
    CHECK(client.server.host == "127.0.0.1");
    // The simulator serves the tracker the client reads, at the address it reads it from.
    CHECK(client.server.port == server.port);
    CHECK(client.server.name == server.trackers.at(0).name);
    CHECK(server.address == "127.0.0.1");
  }
}

TEST_CASE("the TCP write queue never grows past its capacity - a full queue refuses") {
  // The server's pings make the client queue pongs: a server that never reads
  // must meet a bound (the client drops the link on a refusal: write_overflow).
  mocap::TcpWriteQueue queue(64);
  const std::vector<std::uint8_t> message(40, 0xab);
  CHECK(queue.append(message));
  CHECK_FALSE(queue.append(message));  // 80 > 64: refused whole, nothing appended
  CHECK(queue.pending() == 40);
  const auto first = queue.begin_write();
  CHECK(first.size() == 40);
  CHECK(queue.append(message));  // pending again while the first write is in flight
  CHECK_FALSE(queue.append(message));
  CHECK(queue.begin_write().empty());  // one write in flight at a time
  queue.end_write();
  CHECK(queue.begin_write().size() == 40);
  CHECK(queue.capacity() == 64);
}
