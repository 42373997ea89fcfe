// The fake drone's own faults on a virtual clock: its watchdog (no command
// for command_hold_ms: it hovers), a reboot on the ground and in the air, the
// forged navdata a spoofer would send, a battery sag and the wind.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>

#include "ardrone/session/fake_drone_client.hpp"

using namespace quadtrack::test;
using quadtrack::ardrone::Navdata;
using quadtrack::ardrone::NavdataError;

namespace {

Pcmd forward() { return progressive(0.0f, -0.5f, 0.0f, 0.0f); }
VehicleMode mode(const Client& c) { return c.drone.vehicle().mode(); }

}  // namespace

TEST_CASE("fake drone watchdog - no AT command for command_hold_ms (250 ms): it hovers in place") {
  Client c;
  c.connect();
  c.take_off();
  c.fly(600ms, ref_bits::kFly, forward());
  REQUIRE(mode(c) == VehicleMode::kFlying);
  REQUIRE(c.state()(model::kVx) > 0.2);
  // The client goes silent (killed): the last PCMD is held for 250 ms...
  c.run(200ms);
  CHECK(mode(c) == VehicleMode::kFlying);
  // ...then the drone hovers by itself, brakes, and stays up.
  c.run(100ms);
  CHECK(mode(c) == VehicleMode::kHovering);
  c.run(2000ms);
  CHECK(mode(c) == VehicleMode::kHovering);
  CHECK(std::abs(c.state()(model::kVx)) < 0.01);
  CHECK(c.state()(model::kZ) == Approx(1.0));
  CHECK(c.drone.counters().clients_dropped == 1);  // after 2 s, as the real drone
  // Hovering with no client: navdata stopped, the take-off level kept.
  CHECK_FALSE(c.drone.streaming());
  CHECK(c.drone.vehicle().airborne());
}

TEST_CASE(
    "fake drone reboot in the air - silent while down - back in bootstrap at sequence 1 - still "
    "hovering") {
  Client c;
  c.connect();
  c.take_off();
  c.fly(300ms, ref_bits::kFly, forward());
  const auto takeoffs = c.drone.counters().takeoff_commands;
  CHECK(takeoffs == 1);
  REQUIRE_FALSE(c.last.bootstrap());
  c.drone.reboot(c.now, 1.0, true);
  CHECK(c.drone.counters().reboots == 1);
  CHECK(c.drone.rebooting(c.now));
  // While down: commands and triggers are not heard, no navdata.
  const int packets = c.packets;
  c.fly(500ms, ref_bits::kFly, forward());
  c.drone.on_navdata_trigger(c.now);
  c.run(400ms);
  CHECK(c.packets == packets);
  CHECK(c.drone.counters().ignored_while_down > 10);
  CHECK(mode(c) == VehicleMode::kHovering);  // no command acts: hovers
  REQUIRE_FALSE(c.drone.rebooting(c.now + 200ms));
  c.run(200ms);
  // Back: no client until a trigger, then bootstrap from sequence 1.
  CHECK_FALSE(c.drone.streaming());
  c.drone.on_navdata_trigger(c.now);
  c.run(100ms);
  CHECK(c.last.bootstrap());
  CHECK(c.last.sequence <= 2);
  CHECK(sb::has(c.last.state, sb::kFlying));
  // The AT counter restarted: any number is accepted again (here a low one).
  c.seq = 0;
  c.fly(300ms, ref_bits::kFly, Pcmd::hover());
  CHECK(c.drone.last_sequence() < 30);
  CHECK(mode(c) == VehicleMode::kHovering);
  // REF with the take-off bit, as the level it held: no new take-off counted.
  CHECK(c.drone.counters().takeoff_commands == takeoffs);
  CHECK(c.drone.counters().land_commands == 0);
  // A REF without the take-off bit after the reboot is a land.
  c.fly(100ms, ref_bits::kLand, Pcmd::hover());
  CHECK(c.drone.counters().land_commands == 1);
  CHECK(mode(c) == VehicleMode::kLanding);
}

TEST_CASE("fake drone reboot as a power cycle - set down landed - the link forgotten") {
  Client c;
  c.connect();
  c.config("control:altitude_max", "2000");
  c.ctrl_ack();
  c.take_off();
  REQUIRE(c.drone.vehicle().limits().altitude_max == 2.0);
  c.drone.reboot(c.now, 0.5, false);
  c.run(600ms);
  CHECK(mode(c) == VehicleMode::kLanded);
  CHECK(c.state()(model::kZ) == 0.0);
  CHECK(c.drone.bootstrap());
  CHECK_FALSE(c.drone.session_active());
  // Nothing holds a take-off level now: a hover REF without bit 9 keeps it down.
  c.connect();
  c.fly(300ms, ref_bits::kLand, Pcmd::hover());
  CHECK(mode(c) == VehicleMode::kLanded);
}

TEST_CASE(
    "fake drone spoof packet - decodes - claims emergency - empty battery - landed - numbered "
    "ahead") {
  Client c;
  c.connect();
  c.take_off();
  const auto forged = c.drone.spoof_packet();
  Navdata n;
  REQUIRE(quadtrack::ardrone::decode_navdata(forged, n) == NavdataError::kOk);
  CHECK(sb::has(n.state, sb::kEmergency));
  CHECK(sb::has(n.state, sb::kVbatLow));
  CHECK_FALSE(sb::has(n.state, sb::kFlying));
  REQUIRE(n.has_demo);
  CHECK(n.demo.battery_pct == 0);
  CHECK(n.sequence > c.last.sequence + 500);
  CHECK(mode(c) == VehicleMode::kHovering);  // the drone itself is unaffected
}

TEST_CASE("fake drone battery sag - the reading drops at once - below the low mark it lands") {
  FakeDroneSettings settings;
  settings.vehicle.battery_pct = 60;
  settings.vehicle.battery_drain_pct_per_min = 0;
  Client c(settings);
  c.connect();
  c.take_off();
  c.drone.sag_battery(30);
  CHECK(c.drone.vehicle().truth().battery_pct == Approx(30));
  c.fly(100ms, ref_bits::kFly, Pcmd::hover());
  CHECK(c.last.demo.battery_pct == 30);
  c.drone.sag_battery(15);  // 15 %: below battery_low_pct (20)
  c.fly(100ms, ref_bits::kFly, Pcmd::hover());
  CHECK(sb::has(c.drone.state_word(), sb::kVbatLow));
  CHECK(mode(c) == VehicleMode::kLanding);
}

TEST_CASE("fake drone in wind - drifts downwind in hover - uncommanded it moves with the air") {
  Client c;
  c.connect();
  c.take_off();
  const double x0 = c.state()(model::kX), y0 = c.state()(model::kY);
  c.drone.set_wind(1.0, 0.0);
  c.fly(3000ms, ref_bits::kFly, Pcmd::hover());
  // The hover brake holds the vehicle-frame velocity near zero against the
  // damping toward the air: a slow drift downwind (+x), none across.
  const double vx = c.state()(model::kVx);
  CHECK(vx > 0.05);
  CHECK(vx < 0.3);
  CHECK(c.state()(model::kX) - x0 > 0.1);
  CHECK(std::abs(c.state()(model::kY) - y0) < 1e-6);
  // Progressive with zero input: nothing brakes, the vehicle takes up the wind's speed.
  c.fly(10000ms, ref_bits::kFly, progressive(0.0f, 0.0f, 0.0f, 0.0f));
  CHECK(c.state()(model::kVx) == Approx(1.0).margin(0.02));
}
