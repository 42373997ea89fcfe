// The Asio session against the fake drone endpoint over UDP on 127.0.0.1,
// ephemeral ports, each on its own thread. Waits are bounded; assertions are
// on what happens (directions, states), never on how fast.
#include <catch2/catch.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <thread>

#include "quadtrack/ardrone/navdata_state.hpp"
#include "quadtrack/ardrone/session/session.hpp"
#include "quadtrack/common/clock.hpp"
#include "quadtrack/sim/fake_drone_endpoint.hpp"

namespace {

using namespace std::chrono_literals;
using namespace quadtrack::ardrone;
using quadtrack::sim::FakeDroneEndpoint;
using quadtrack::sim::FakeDroneEndpointSettings;
using quadtrack::sim::FakeDroneSnapshot;
using quadtrack::sim::VehicleMode;
namespace model = quadtrack::model;

// An io_context on its own thread, running one started object.
class Runner {
 public:
  ~Runner() { join(); }
  void run() {
    thread_ = std::thread([this] { io.run(); });
  }
  void join() {
    io.stop();
    if (thread_.joinable()) thread_.join();
  }
  asio::io_context io;

 private:
  std::thread thread_;
};

FakeDroneEndpointSettings drone_settings() {
  FakeDroneEndpointSettings s;
  s.address = "127.0.0.1";
  s.at_port = 0;  // ephemeral
  s.navdata_port = 0;
  s.drone.vehicle.takeoff_s = 1.0;
  return s;
}

struct World {
  World() : drone(drone_runner.io, drone_settings()) {
    drone.start();
    drone_runner.run();
    connect_session();
  }
  ~World() {
    session_runner.reset();  // stop the session's thread before destroying the session
    session.reset();
    drone_runner.join();
  }

  void connect_session() {
    SessionSettings s;
    s.host = "127.0.0.1";
    s.local_address = "127.0.0.1";
    s.at_port = drone.at_port();
    s.navdata_port = drone.navdata_port();
    session_runner = std::make_unique<Runner>();
    session = std::make_unique<Session>(session_runner->io, s);
    session->start();
    session_runner->run();
  }
  void disconnect_session() {
    session_runner->join();
    session_runner.reset();
    session.reset();
  }

  // Polls `done` every 10 ms for at most `timeout`, feeding `command` to the
  // session as a control loop does.
  bool wait(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto end = quadtrack::Clock::now() + timeout;
    while (quadtrack::Clock::now() < end) {
      if (session) session->set_command(command);
      if (done()) return true;
      std::this_thread::sleep_for(10ms);
    }
    return done();
  }
  bool wait_request(std::uint32_t id, std::chrono::milliseconds timeout) {
    return wait(
        [&] {
          const SessionStatus s = session->status();
          return s.request_id == id && s.request_state == RequestState::kDone;
        },
        timeout);
  }
  bool ready() const {
    const SessionStatus s = session->status();
    return s.link == LinkState::kReady && s.configured;
  }
  FakeDroneSnapshot snap() const { return drone.snapshot(); }
  model::State state() const { return drone.snapshot().truth.state; }

  void take_off() {
    REQUIRE(wait([&] { return ready(); }, 10s));
    REQUIRE(wait_request(session->request(FlightRequest::kTakeoff), 10s));
    REQUIRE(snap().truth.mode == VehicleMode::kHovering);
  }
  // Commands u(control) = 0.6 until the drone has moved 0.1 m (or rad) along
  // state `state_index` in the direction of `sign` (5 s at most); then hovers.
  bool moves(int control, int state_index, double sign) {
    const double start = state()(state_index);
    command.u.setZero();
    command.u(control) = 0.6;
    command.hover = false;
    const bool moved = wait([&] { return sign * (state()(state_index) - start) > 0.1; }, 5s);
    command = SessionCommand{};
    return moved;
  }

  Runner drone_runner;
  FakeDroneEndpoint drone;
  std::unique_ptr<Runner> session_runner;
  std::unique_ptr<Session> session;
  SessionCommand command;  // hover
};

}  // namespace

TEST_CASE("loopback: connect, configure, take off, hover, move on each axis, land") {
  World w;
  CHECK(w.session->local_at_port() != 0);
  CHECK(w.session->local_navdata_port() != 0);
  w.take_off();
  CHECK_FALSE(w.snap().bootstrap);
  CHECK(w.snap().counters.configs_applied == 10);

  // x forward, y left, z up, psi counter-clockwise (docs/architecture.md).
  CHECK(w.moves(model::kUf, model::kX, +1.0));
  CHECK(w.moves(model::kUs, model::kY, +1.0));
  CHECK(w.moves(model::kUz, model::kZ, +1.0));
  CHECK(w.moves(model::kUpsi, model::kPsi, +1.0));
  w.command = SessionCommand{};  // hover
  REQUIRE(w.wait([&] { return w.snap().truth.mode == VehicleMode::kHovering; }, 5s));

  REQUIRE(w.wait_request(w.session->request(FlightRequest::kLand), 10s));
  CHECK(w.snap().truth.mode == VehicleMode::kLanded);
  const SessionStatus s = w.session->status();
  CHECK(s.error == SessionError::kNone);
  CHECK(s.counters.navdata.accepted > 20);
  CHECK(s.counters.navdata.rejected_total() == 0);
  CHECK(s.counters.send_errors == 0);
  CHECK(w.snap().counters.sequence_rejected == 0);
  CHECK(w.snap().counters.at.rejected_total() == 0);
  CHECK(s.navdata.has_demo);
  CHECK(s.navdata.demo.major() == static_cast<std::uint16_t>(CtrlState::kLanded));
}

TEST_CASE("loopback: a new session connecting to a flying drone keeps it flying") {
  World w;
  w.take_off();
  w.disconnect_session();  // the daemon stops (or crashes)
  w.connect_session();
  bool stayed_up = true;
  REQUIRE(w.wait(
      [&] {
        stayed_up &= w.snap().truth.mode == VehicleMode::kHovering;
        return w.ready();
      },
      10s));
  w.wait(  // and a while longer
      [&] {
        stayed_up &= w.snap().truth.mode == VehicleMode::kHovering;
        return false;
      },
      1s);
  CHECK(stayed_up);
  CHECK(w.snap().truth.mode == VehicleMode::kHovering);
  CHECK(w.session->status().ref_takeoff);
}

TEST_CASE("loopback: a stalled command stream: the drone hovers, drops the client, recovers") {
  World w;
  w.take_off();
  w.command.u(model::kUf) = 0.5;
  w.command.hover = false;
  REQUIRE(w.wait([&] { return w.snap().truth.mode == VehicleMode::kFlying; }, 5s));

  // Block the session's thread for 2.5 s (a GC pause, a blocked syscall...).
  asio::post(w.session_runner->io, [] { std::this_thread::sleep_for(2500ms); });
  CHECK(w.wait([&] { return w.snap().truth.mode == VehicleMode::kHovering; }, 2s));
  CHECK(w.wait([&] { return w.snap().counters.clients_dropped == 1; }, 4s));
  CHECK(w.snap().truth.mode == VehicleMode::kHovering);  // dropped: still in the air

  REQUIRE(w.wait(
      [&] {
        const SessionStatus s = w.session->status();
        return s.counters.reconnects >= 1 && w.ready() && w.snap().streaming;
      },
      10s));
  CHECK(w.snap().truth.mode != VehicleMode::kLanding);
  CHECK(w.snap().truth.mode != VehicleMode::kLanded);
  CHECK(w.session->status().ref_takeoff);
  CHECK(w.session->status().counters.tick_jitter_max_ms > 2000.0);  // the stall shows up
  CHECK(w.moves(model::kUf, model::kX, +1.0));
}

TEST_CASE("loopback: emergency enter and clear") {
  World w;
  w.take_off();
  REQUIRE(w.wait_request(w.session->request(FlightRequest::kEmergency), 3s));
  CHECK(w.snap().truth.mode == VehicleMode::kEmergency);
  CHECK(state_bits::has(w.snap().state_word, state_bits::kEmergency));
  REQUIRE(w.wait([&] { return w.state()(model::kZ) == 0.0; }, 3s));
  REQUIRE(w.wait_request(w.session->request(FlightRequest::kClearEmergency), 3s));
  CHECK(w.snap().truth.mode == VehicleMode::kLanded);
  CHECK(w.snap().counters.emergency_toggles == 2);
  CHECK_FALSE(w.session->status().ref_takeoff);
  CHECK(w.session->status().error == SessionError::kNone);
}
