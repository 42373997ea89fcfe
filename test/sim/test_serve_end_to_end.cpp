// End to end, as a user runs it: the `quadtrack-sim serve` process (fake drone
// + VRPN server, config/sim.yaml, ephemeral loopback ports) flown by the
// AR.Drone session, with the pose read back by the VRPN client in both modes;
// and its simulated target (sim.target), a second tracker.
#include <asio/io_context.hpp>
#include <asio/post.hpp>
#include <catch2/catch.hpp>
#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <thread>

#include "quadtrack/ardrone/session/io/session.hpp"
#include "quadtrack/common/clock.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/mocap/client/vrpn_client.hpp"
#include "support/sim_serve.hpp"

using namespace quadtrack;
using namespace std::chrono_literals;

namespace {

// Polls `done` every 20 ms for at most `limit`.
bool wait_for(const std::function<bool()>& done, std::chrono::milliseconds limit) {
  const auto deadline = quadtrack::Clock::now() + limit;
  while (quadtrack::Clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return done();
}

}  // namespace

TEST_CASE("serve: the session flies the simulator and VRPN reports the motion") {
  const bool tcp_only = GENERATE(false, true);
  INFO("VRPN mode: " << (tcp_only ? "tcp://" : "call-back"));
  test::SimServe serve(30.0, {"sim.drone.takeoff_s=1.0"});
  REQUIRE(serve.read_ports());
  const auto cfg =
      config::load_layered(QUADTRACK_SOURCE_DIR "/config/sim.yaml", serve.client_sets(tcp_only));

  asio::io_context io;
  ardrone::Session session(io, ardrone::SessionSettings::from_config(cfg));
  mocap::VrpnClient client(io, mocap::ClientSettings::from_config(cfg, "mocap"));
  session.start();
  client.start();
  std::thread io_thread([&io] { io.run(); });

  const auto pose = [&client] {
    mocap::TrackedPose p;
    return client.latest(0, p) ? std::optional(p) : std::nullopt;
  };
  const auto airborne_state = [&session] {
    const auto s = session.status();
    return s.has_navdata && ardrone::is_airborne(s.navdata.demo.major());
  };

  CHECK(wait_for([&] { return session.status().link == ardrone::LinkState::kReady; }, 10s));
  CHECK(session.status().configured);
  REQUIRE(wait_for([&] { return pose().has_value(); }, 10s));
  CHECK(pose()->position[2] == Approx(0.0).margin(0.01));  // on the ground

  session.request(ardrone::FlightRequest::kTakeoff);
  CHECK(wait_for([&] { return session.status().request_state == ardrone::RequestState::kDone; },
                 10s));
  CHECK(airborne_state());
  CHECK(wait_for([&] { return pose()->position[2] > 0.5; }, 10s));

  // Forward (u_f > 0) moves the vehicle along world +x (yaw 0), as VRPN sees it.
  const double x0 = pose()->position[0];
  ardrone::SessionCommand forward;
  forward.hover = false;
  forward.u(model::kUf) = 0.5;
  const auto forward_until = quadtrack::Clock::now() + 1500ms;
  while (quadtrack::Clock::now() < forward_until) {
    session.set_command(forward);
    std::this_thread::sleep_for(30ms);
  }
  session.set_command(ardrone::SessionCommand{});  // hover
  CHECK(pose()->position[0] > x0 + 0.2);
  CHECK(std::abs(pose()->position[1]) < 0.1);

  session.request(ardrone::FlightRequest::kLand);
  CHECK(wait_for([&] { return pose()->position[2] < 0.05; }, 15s));
  CHECK(wait_for([&] { return !airborne_state(); }, 5s));

  asio::post(io, [&] {
    client.stop();
    session.stop();
  });
  io_thread.join();
  CHECK(client.counters().poses > 0);
}

TEST_CASE("serve - the target is a second tracker that moves after the first take-off") {
  test::SimServe serve(
      30.0, {"sim.drone.takeoff_s=1.0", "sim.target.enabled=true", "sim.target.path=square",
             "sim.target.speed_mps=0.5", "sim.target.start=[0.5, -1]", "sim.target.height_m=0.2"});
  REQUIRE(serve.read_ports());
  auto sets = serve.client_sets();
  sets.push_back("mocap.extra_trackers=[target]");
  const auto cfg = config::load_layered(QUADTRACK_SOURCE_DIR "/config/sim.yaml", sets);

  asio::io_context io;
  ardrone::Session session(io, ardrone::SessionSettings::from_config(cfg));
  mocap::VrpnClient client(io, mocap::ClientSettings::from_config(cfg, "mocap"));
  REQUIRE(client.subscription_count() == 2);
  session.start();
  client.start();
  std::thread io_thread([&io] { io.run(); });
  const auto target = [&client] {
    mocap::TrackedPose p;
    return client.latest(1, p) ? std::optional(p) : std::nullopt;
  };

  REQUIRE(wait_for([&] { return target().has_value(); }, 10s));
  // On the ground: the target waits at its start.
  CHECK(target()->position[0] == Approx(0.5).margin(1e-6));
  CHECK(target()->position[1] == Approx(-1.0).margin(1e-6));
  CHECK(target()->position[2] == Approx(0.2).margin(1e-6));
  std::this_thread::sleep_for(500ms);
  CHECK(target()->position[0] == Approx(0.5).margin(1e-6));

  REQUIRE(wait_for([&] { return session.status().link == ardrone::LinkState::kReady; }, 10s));
  session.request(ardrone::FlightRequest::kTakeoff);
  // After the take-off it drives along the square's first side (+x at 0.5 m/s).
  CHECK(wait_for([&] { return target()->position[0] > 1.0; }, 10s));
  CHECK(target()->position[1] == Approx(-1.0).margin(1e-6));
  CHECK(target()->yaw == Approx(0.0).margin(1e-6));
  CHECK(client.counters().poses > 100);

  session.request(ardrone::FlightRequest::kLand);
  std::this_thread::sleep_for(200ms);
  asio::post(io, [&] {
    client.stop();
    session.stop();
  });
  io_thread.join();
}
