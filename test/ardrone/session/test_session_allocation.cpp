// SessionCore::on_navdata() and update() must not allocate: this executable's
// global operator new counts every allocation, and the test sums the count
// around the session's calls only (the fake drone and the test may allocate).
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>
#include <vector>

#include "quadtrack/ardrone/session/session_core.hpp"
#include "quadtrack/sim/drone/fake_drone.hpp"
#include "support/allocation_counter.hpp"

using namespace std::chrono_literals;
using namespace quadtrack::ardrone;

TEST_CASE("session core allocates nothing per packet or tick - through a whole flight") {
  SessionSettings settings;
  settings.host = "127.0.0.1";
  SessionCore core(settings);
  quadtrack::TimePoint now = quadtrack::TimePoint{} + 1000s;
  quadtrack::sim::FakeDrone drone(quadtrack::sim::FakeDroneSettings{}, now);
  SessionOutput out;
  SessionCommand command;

  // The counter works: a vector allocates.
  const long probe = quadtrack::test::allocation_count();
  { std::vector<double> v(3); }
  REQUIRE(quadtrack::test::allocation_count() == probe + 1);

  long in_session = 0;
  const auto count = [&](auto&& call) {
    const long before = quadtrack::test::allocation_count();
    call();
    in_session += quadtrack::test::allocation_count() - before;
  };
  count([&] { core.start(now); });
  quadtrack::TimePoint next_tick = now;
  bool navdata_up = true;
  bool flew = false;
  // Connect, take off, move, link loss and recovery, emergency, clear.
  for (int ms = 0; ms < 30000; ++ms) {
    now += 1ms;
    if (ms % 5 == 0) {
      const auto packet = drone.update(now);
      if (!packet.empty() && navdata_up) count([&] { core.on_navdata(packet, now); });
    }
    if (ms == 3000) count([&] { core.request(FlightRequest::kTakeoff, now); });
    if (ms == 8000) command = SessionCommand{quadtrack::model::Control(0.5, 0.2, 0.1, -0.3), false};
    if (ms == 10000) navdata_up = false;
    if (ms == 13000) navdata_up = true;
    if (ms == 20000) count([&] { core.request(FlightRequest::kEmergency, now); });
    if (ms == 23000) count([&] { core.request(FlightRequest::kClearEmergency, now); });
    flew |= drone.vehicle().mode() == quadtrack::sim::VehicleMode::kFlying;
    if (now >= next_tick) {
      next_tick += settings.period();
      count([&] { core.update(now, command, now, out); });
      if (out.send_trigger) drone.on_navdata_trigger(now);
      for (const AtBatch& datagram : out.datagrams()) drone.on_at_datagram(datagram.bytes(), now);
    }
  }
  CHECK(flew);
  CHECK(core.status().counters.reconnects >= 1);  // the loss really happened
  CHECK(drone.counters().emergency_toggles == 2);
  CHECK(core.status().counters.navdata.accepted > 300);
  CHECK(in_session == 0);
}
