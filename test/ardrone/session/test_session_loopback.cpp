// The Asio session against the fake drone endpoint over UDP on 127.0.0.1,
// ephemeral ports, each on its own thread. Waits are bounded; assertions are
// on what happens (directions, states), never on how fast.
#include <catch2/catch.hpp>
#include <chrono>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "quadtrack/ardrone/navdata_encoder.hpp"
#include "quadtrack/ardrone/navdata_state.hpp"
#include "quadtrack/ardrone/session/io/session.hpp"
#include "quadtrack/common/clock.hpp"
#include "quadtrack/common/datagram_tap.hpp"
#include "quadtrack/sim/drone/fake_drone_endpoint.hpp"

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
  explicit World(quadtrack::DatagramTap* session_tap = nullptr)
      : drone(drone_runner.io, drone_settings()), tap(session_tap) {
    drone.start();
    drone_runner.run();
    connect_session();
  }
  ~World() {
    disconnect_session();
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
    if (tap != nullptr) session->set_tap(tap);
    session->start();
    session_runner->run();
  }
  // The session's thread stops first, then the session goes (its destructor still
  // uses its sockets and timer), then the io_context that owns their services.
  void disconnect_session() {
    if (session_runner) session_runner->join();
    session.reset();
    session_runner.reset();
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
  quadtrack::DatagramTap* tap = nullptr;
};

}  // namespace

TEST_CASE("loopback: connect - configure - take off - hover - move on each axis - land") {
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

TEST_CASE("loopback: a stalled command stream: the drone hovers - drops the client - recovers") {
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

namespace {

// A tap that keeps copies of what it is shown (the test's own, not the
// daemon's recorder): sized for a few seconds of traffic.
class RecordingTap : public quadtrack::DatagramTap {
 public:
  struct Entry {
    quadtrack::TapRecord record;
    std::string bytes;
  };
  void on_datagram(const quadtrack::TapRecord& record) noexcept override {
    const std::lock_guard lock(mutex_);
    if (entries_.size() >= 20000) return;
    entries_.push_back({record, std::string(record.payload.begin(), record.payload.end())});
    entries_.back().record.payload = {};
  }
  std::vector<Entry> entries() const {
    const std::lock_guard lock(mutex_);
    return entries_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
};

// Runs `f` on the session's io thread and waits for it (bounded).
template <typename F>
auto on_io(World& w, F&& f) -> decltype(f()) {
  std::promise<decltype(f())> result;
  auto future = result.get_future();
  asio::post(w.session_runner->io, [&] { result.set_value(f()); });
  REQUIRE(future.wait_for(5s) == std::future_status::ready);
  return future.get();
}

constexpr std::uint32_t kLoopback = 0x7f000001;  // 127.0.0.1, host order

}  // namespace

TEST_CASE("loopback: navdata from another sender than the drone is counted and never decoded") {
  World w;
  REQUIRE(w.wait([&] { return w.ready(); }, 10s));
  // A valid packet from another port of the same host: not the drone.
  NavdataWriter writer;
  NavdataDemo demo;
  demo.ctrl_state = make_ctrl_state(CtrlState::kFlying);
  const std::uint32_t sequence = w.session->status().navdata.sequence + 1000;
  const auto packet = writer.demo_packet(state_bits::kNavdataDemo, sequence, demo);
  asio::io_context io;
  asio::ip::udp::socket stranger(
      io, asio::ip::udp::endpoint(asio::ip::make_address_v4("127.0.0.1"), 0));
  const asio::ip::udp::endpoint to(asio::ip::make_address_v4("127.0.0.1"),
                                   w.session->local_navdata_port());
  const auto accepted = w.session->status().counters.navdata.accepted;
  for (int i = 0; i < 5; ++i) stranger.send_to(asio::buffer(packet.data(), packet.size()), to);
  REQUIRE(w.wait([&] { return w.session->status().counters.navdata_foreign >= 5; }, 5s));
  const SessionStatus s = w.session->status();
  CHECK(s.counters.navdata_foreign == 5);
  CHECK(s.navdata.sequence < sequence);  // the stranger's packet was never taken
  CHECK(s.counters.navdata.accepted >= accepted);
  CHECK(s.navdata.demo.major() == static_cast<std::uint16_t>(CtrlState::kLanded));
}

TEST_CASE("loopback: emergency then land from the caller within one tick sends the emergency") {
  World w;
  w.take_off();
  const auto emergency = w.session->request(FlightRequest::kEmergency);
  w.session->request(FlightRequest::kLand);  // microseconds later: the same tick
  REQUIRE(w.wait([&] { return w.snap().truth.mode == VehicleMode::kEmergency; }, 3s));
  const SessionStatus s = w.session->status();
  CHECK(s.request == FlightRequest::kEmergency);
  CHECK(s.request_id == emergency);
  CHECK(s.counters.requests_superseded == 1);
}

TEST_CASE("loopback: stop() leaves a hover PCMD as the last command the drone heard") {
  World w;
  w.take_off();
  w.command.u(model::kUf) = 0.5;
  w.command.hover = false;
  REQUIRE(w.wait([&] { return w.snap().truth.mode == VehicleMode::kFlying; }, 5s));
  REQUIRE(w.snap().last_pcmd_progressive);
  const auto commands = w.snap().counters.at.commands;
  w.disconnect_session();  // stop() on destruction, after the io thread ended
  REQUIRE(w.wait([&] { return w.snap().counters.at.commands >= commands + 2; }, 2s));
  CHECK_FALSE(w.snap().last_pcmd_progressive);
  CHECK(w.snap().truth.mode != VehicleMode::kLanding);  // still flying: hovering
}

TEST_CASE("loopback: send_now sends the command at once when flying and only stores it otherwise") {
  RecordingTap tap;
  World w(&tap);
  REQUIRE(w.wait([&] { return w.ready(); }, 10s));
  SessionCommand forward;
  forward.u(model::kUf) = 0.5;
  forward.hover = false;
  // On the ground: not sent, only stored (hover anyway: not flying).
  CHECK(on_io(w, [&] { return w.session->send_now(forward); }) == quadtrack::TimePoint{});
  w.take_off();
  const auto before = tap.entries().size();
  // A send_now within drone.min_at_interval_ms of the keep-alive tick's datagram is
  // rightly held back (the send-rate ceiling) and returns no time: ask again, bounded.
  quadtrack::TimePoint sent{};
  for (int attempt = 0; attempt < 50 && sent == quadtrack::TimePoint{}; ++attempt) {
    sent = on_io(w, [&] { return w.session->send_now(forward); });
    if (sent == quadtrack::TimePoint{}) std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  CHECK(sent != quadtrack::TimePoint{});
  const auto entries = tap.entries();
  bool found = false;
  for (std::size_t i = before; i < entries.size(); ++i) {
    const auto& e = entries[i];
    if (e.record.direction != quadtrack::TapDirection::kOut || e.record.time != sent) continue;
    found = true;
    CHECK(e.bytes.find("AT*REF=") != std::string::npos);
    CHECK(e.bytes.find(",1,0,-1090519040,0,0\r") != std::string::npos);  // pitch -0.5
    CHECK(e.record.destination.port == w.drone.at_port());
  }
  CHECK(found);
  // The command stays the setpoint of the ticks that follow.
  REQUIRE(w.wait([&] { return w.snap().truth.mode == VehicleMode::kFlying; }, 5s));
}

TEST_CASE("loopback: the tap sees every AT datagram sent and every navdata datagram received") {
  RecordingTap tap;
  World w(&tap);  // set before start(): it sees the first datagram
  REQUIRE(w.wait([&] { return w.ready(); }, 10s));
  // Both read on the io thread at one moment.
  const auto [s, entries] =
      on_io(w, [&] { return std::make_pair(w.session->status(), tap.entries()); });
  std::uint64_t at_out = 0;
  std::uint64_t navdata_in = 0;
  for (const auto& e : entries) {
    CHECK(e.record.transport == quadtrack::TapTransport::kUdp);
    CHECK(e.record.time != quadtrack::TimePoint{});
    CHECK_FALSE(e.bytes.empty());
    if (e.record.direction == quadtrack::TapDirection::kOut &&
        e.record.destination.port == w.drone.at_port()) {
      ++at_out;
      CHECK(e.record.source.address == kLoopback);
      CHECK(e.record.source.port == w.session->local_at_port());
      CHECK(e.record.destination.address == kLoopback);
      CHECK(e.bytes.starts_with("AT*"));
    } else if (e.record.direction == quadtrack::TapDirection::kIn) {
      ++navdata_in;
      CHECK(e.record.source.address == kLoopback);
      CHECK(e.record.source.port == w.drone.navdata_port());
      CHECK(e.record.destination.address == kLoopback);
      CHECK(e.record.destination.port == w.session->local_navdata_port());
    }
  }
  // The tap was set before the first datagram: the counts are the session's own.
  CHECK(at_out == s.counters.at_datagrams_sent);
  CHECK(navdata_in == s.counters.navdata.accepted + s.counters.navdata.rejected_total());
  CHECK(at_out > 0);
  CHECK(navdata_in > 0);
}
