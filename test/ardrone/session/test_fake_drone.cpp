// The fake drone's rules, driven with hand-built AT datagrams on a virtual clock.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>

#include "ardrone/session/fake_drone_client.hpp"

using namespace quadtrack::test;

TEST_CASE("fake drone accepts a first command of any number - then only greater numbers or 1") {
  Client c;
  c.seq = 99;
  c.ref(ref_bits::kLand);  // 100: the first command of a session
  CHECK(c.drone.last_sequence() == 100);
  c.seq = 98;
  c.ref(ref_bits::kLand);  // 99: older, dropped
  c.seq = 99;
  c.ref(ref_bits::kLand);  // 100 again: not greater, dropped
  CHECK(c.drone.counters().sequence_rejected == 2);
  c.ref(ref_bits::kLand);  // 101
  CHECK(c.drone.last_sequence() == 101);
  c.seq = 0;
  c.ref(ref_bits::kLand);  // 1 resets the counter
  c.ref(ref_bits::kLand);  // 2
  CHECK(c.drone.last_sequence() == 2);
  CHECK(c.drone.counters().sequence_rejected == 2);
  CHECK(c.drone.counters().at.commands == 6);
}

TEST_CASE(
    "fake drone sets the com watchdog after 50 ms without commands - cleared only by COMWDG") {
  Client c;
  c.drone.on_navdata_trigger(c.now);
  c.fly(300ms, ref_bits::kLand, Pcmd::hover());
  CHECK(sb::has(c.last.state, sb::kComWatchdog));  // set since boot: commands alone do not clear it
  c.send([&](AtBatch& b) { b.comwdg(++c.seq); });
  c.fly(300ms, ref_bits::kLand, Pcmd::hover());
  CHECK_FALSE(sb::has(c.last.state, sb::kComWatchdog));
  c.run(80ms);  // > 50 ms of silence
  CHECK(sb::has(c.drone.state_word(), sb::kComWatchdog));
  c.fly(300ms, ref_bits::kLand, Pcmd::hover());
  CHECK(sb::has(c.drone.state_word(), sb::kComWatchdog));
}

TEST_CASE("fake drone drops a silent client after 2 s: navdata stops and the counter resets") {
  Client c;
  c.drone.on_navdata_trigger(c.now);
  c.fly(500ms, ref_bits::kLand, Pcmd::hover());
  c.run(1900ms);
  CHECK(c.drone.streaming());
  CHECK(c.drone.counters().clients_dropped == 0);
  c.run(200ms);
  CHECK_FALSE(c.drone.streaming());
  CHECK_FALSE(c.drone.session_active());
  CHECK(c.drone.counters().clients_dropped == 1);
  const int packets = c.packets;
  c.run(500ms);
  CHECK(c.packets == packets);  // no navdata to a dropped client
  // The next client may start at any number, even below the old one.
  c.seq = 4;
  c.ref(ref_bits::kLand);
  CHECK(c.drone.last_sequence() == 5);
  CHECK(c.drone.counters().sequence_rejected == 0);
}

TEST_CASE("fake drone leaves bootstrap after the navdata_demo CONFIG then ACK then CTRL 5 0") {
  Client c;
  c.drone.on_navdata_trigger(c.now);
  c.run(200ms);
  REQUIRE(c.packets > 0);
  CHECK(c.last_size == quadtrack::ardrone::kBootstrapPacketBytes);
  CHECK(c.last.bootstrap());
  CHECK_FALSE(c.last.has_demo);

  c.config("general:navdata_demo", "TRUE");  // plain CONFIG, as node-ar-drone sends it
  c.run(100ms);
  CHECK(sb::has(c.last.state, sb::kCommandAck));
  CHECK(c.last.bootstrap());  // until the ACK is acknowledged
  c.ctrl_ack();
  c.run(100ms);
  CHECK_FALSE(sb::has(c.last.state, sb::kCommandAck));
  CHECK_FALSE(c.last.bootstrap());
  CHECK(sb::has(c.last.state, sb::kNavdataDemo));
  CHECK(c.last.has_demo);
  CHECK(c.last_size == quadtrack::ardrone::kDemoPacketBytes);
  CHECK(c.last.demo.major() == static_cast<std::uint16_t>(quadtrack::ardrone::CtrlState::kLanded));
  CHECK(c.last.demo.battery_pct == 100);
}

TEST_CASE("fake drone sends demo navdata at 15 Hz and full navdata at 200 Hz") {
  Client c;
  c.drone.on_navdata_trigger(c.now);
  c.config("general:navdata_demo", "TRUE");
  c.ctrl_ack();
  c.fly(1000ms, ref_bits::kLand, Pcmd::hover());  // settle, keep the client alive
  int before = c.packets;
  c.fly(1980ms, ref_bits::kLand, Pcmd::hover());  // 66 ticks of 30 ms
  CHECK(std::abs((c.packets - before) - 30) <= 1);

  c.config("general:navdata_demo", "FALSE");
  c.ctrl_ack();
  c.fly(300ms, ref_bits::kLand, Pcmd::hover());
  before = c.packets;
  c.fly(990ms, ref_bits::kLand, Pcmd::hover());
  CHECK(std::abs((c.packets - before) - 198) <= 2);
  CHECK(c.last_size == quadtrack::ardrone::kFullModePacketBytes);
  CHECK_FALSE(sb::has(c.last.state, sb::kNavdataDemo));
  CHECK(c.last.has_time);
}

TEST_CASE("fake drone ignores CONFIG without the right CONFIG_IDS once a session is active") {
  FakeDroneSettings settings;
  settings.initial_session_id = "deadbeef";  // left active by another tool
  Client c(settings);
  c.config("control:altitude_max", "1500");
  CHECK(c.drone.counters().configs_ignored == 1);
  CHECK_FALSE(sb::has(c.drone.state_word(), sb::kCommandAck));
  CHECK(c.drone.vehicle().limits().altitude_max == Approx(3.0));

  c.send([&](AtBatch& b) {  // wrong profile id
    b.config_ids(++c.seq, "deadbeef", "11111111", "00000000");
    b.config(++c.seq, "control:altitude_max", "1500");
  });
  CHECK(c.drone.counters().configs_ignored == 2);

  c.send([&](AtBatch& b) {
    b.config_ids(++c.seq, "deadbeef", "00000000", "00000000");
    b.config(++c.seq, "control:altitude_max", "1500");
  });
  CHECK(c.drone.counters().configs_applied == 1);
  CHECK(sb::has(c.drone.state_word(), sb::kCommandAck));
  CHECK(c.drone.vehicle().limits().altitude_max == Approx(1.5));

  // Switching to our own ids takes CONFIG_IDS + custom:session_id.
  c.ctrl_ack();
  c.send([&](AtBatch& b) {
    b.config_ids(++c.seq, "5174a001", "00000000", "00000000");
    b.config(++c.seq, "custom:session_id", "5174a001");
  });
  CHECK(c.drone.session_id() == "5174a001");
}

TEST_CASE(
    "fake drone reads CONFIG values with a '.' only - and clamps them to the firmware range") {
  Client c;
  // A comma locale's text (docs/protocols/ardrone.md §2.2).
  c.config("control:euler_angle_max", "5,2");
  CHECK(c.drone.counters().config_bad_values == 1);
  CHECK(c.drone.vehicle().limits().euler_angle_max == Approx(0.2094));
  c.ctrl_ack();
  c.config("control:euler_angle_max", "0.35");
  CHECK(c.drone.vehicle().limits().euler_angle_max == Approx(0.35));
  c.ctrl_ack();
  c.config("control:control_vz_max", "5000");  // mm/s, above 2000
  CHECK(c.drone.vehicle().limits().control_vz_max == Approx(2.0));
}

TEST_CASE("fake drone toggles emergency on the rising edge of REF bit 8 - not on its level") {
  Client c;
  c.take_off();
  c.fly(300ms, ref_bits::kEmergencyPulse, Pcmd::hover());  // bit 8 held for 10 commands
  CHECK(c.drone.counters().emergency_toggles == 1);
  CHECK(c.drone.vehicle().mode() == VehicleMode::kEmergency);
  CHECK(sb::has(c.drone.state_word(), sb::kEmergency));
  c.fly(700ms, ref_bits::kLand, Pcmd::hover());  // motors cut: it falls
  CHECK(c.state()(model::kZ) == 0.0);
  CHECK(c.drone.vehicle().mode() == VehicleMode::kEmergency);
  c.fly(100ms, ref_bits::kEmergencyPulse, Pcmd::hover());
  CHECK(c.drone.counters().emergency_toggles == 2);
  CHECK(c.drone.vehicle().mode() == VehicleMode::kLanded);
  CHECK_FALSE(sb::has(c.drone.state_word(), sb::kEmergency));
}

TEST_CASE(
    "fake drone takes off to its take-off altitude - then hovers - and clearing bit 9 lands it") {
  Client c;
  c.fly(1000ms, ref_bits::kFly, Pcmd::hover());
  CHECK(c.drone.vehicle().mode() == VehicleMode::kTakingOff);
  CHECK(sb::has(c.drone.state_word(), sb::kFlying));
  c.fly(2000ms, ref_bits::kFly, Pcmd::hover());
  CHECK(c.drone.vehicle().mode() == VehicleMode::kHovering);
  CHECK(c.state()(model::kZ) == Approx(1.0));
  c.fly(500ms, ref_bits::kLand, Pcmd::hover());
  CHECK(c.drone.vehicle().mode() == VehicleMode::kLanding);
  c.fly(2000ms, ref_bits::kLand, Pcmd::hover());  // 1 m at 0.5 m/s
  CHECK(c.drone.vehicle().mode() == VehicleMode::kLanded);
  CHECK(c.state()(model::kZ) == 0.0);
  CHECK_FALSE(sb::has(c.drone.state_word(), sb::kFlying));
}

TEST_CASE("fake drone moves the way PCMD says - on each axis") {
  Client c;
  c.connect();
  c.take_off();
  const model::State start = c.state();
  c.fly(1000ms, ref_bits::kFly, progressive(0.0f, -0.5f, 0.0f, 0.0f));  // nose down: forward
  CHECK(c.state()(model::kX) - start(model::kX) > 0.2);
  CHECK(c.drone.vehicle().mode() == VehicleMode::kFlying);
  CHECK(c.last.demo.theta_mdeg < 0.0f);  // nose down
  CHECK(c.last.demo.vx_mm_s > 100.0f);

  model::State s = c.state();
  c.fly(1000ms, ref_bits::kFly,
        progressive(0.5f, 0.0f, 0.0f, 0.0f));  // bank right: -y (W is y left)
  CHECK(c.state()(model::kY) - s(model::kY) < -0.2);
  CHECK(c.last.demo.vy_mm_s > 100.0f);  // navdata vy > 0 is right

  s = c.state();
  c.fly(1000ms, ref_bits::kFly, progressive(0.0f, 0.0f, 0.5f, 0.0f));
  CHECK(c.state()(model::kZ) - s(model::kZ) == Approx(0.5).margin(0.05));  // climb_gain 1 m/s

  s = c.state();
  c.fly(1000ms, ref_bits::kFly, progressive(0.0f, 0.0f, 0.0f, 0.5f));           // clockwise
  CHECK(c.state()(model::kPsi) - s(model::kPsi) == Approx(-0.8).margin(0.08));  // 1.6 rad/s
  CHECK(c.last.demo.psi_mdeg > 0.0f);  // navdata heading is clockwise
}

TEST_CASE("fake drone holds position on PCMD flag 0 and when commands stop") {
  Client c;
  c.take_off();
  c.fly(1000ms, ref_bits::kFly, progressive(0.0f, -1.0f, 0.0f, 0.0f));
  REQUIRE(c.state()(model::kVx) > 0.5);
  const double x_at_hover = c.state()(model::kX);
  c.fly(1500ms, ref_bits::kFly, Pcmd::hover());
  CHECK(std::abs(c.state()(model::kVx)) < 0.01);
  CHECK(c.state()(model::kX) - x_at_hover < 0.6);  // brakes within a short distance
  CHECK(c.drone.vehicle().mode() == VehicleMode::kHovering);

  // A held PCMD lapses after command_hold_ms without commands: the drone hovers.
  c.fly(500ms, ref_bits::kFly, progressive(0.0f, -1.0f, 0.0f, 0.0f));
  c.run(1500ms);
  CHECK(c.drone.vehicle().mode() == VehicleMode::kHovering);
  CHECK(std::abs(c.state()(model::kVx)) < 0.01);
  CHECK(c.state()(model::kZ) == Approx(1.0));
}

TEST_CASE("fake drone stops at control:altitude_max and at the ground") {
  Client c;
  c.config("control:altitude_max", "2000");  // mm
  c.ctrl_ack();
  c.take_off();
  c.fly(3000ms, ref_bits::kFly, progressive(0.0f, 0.0f, 1.0f, 0.0f));
  CHECK(c.state()(model::kZ) == 2.0);
  c.fly(4000ms, ref_bits::kFly, progressive(0.0f, 0.0f, -1.0f, 0.0f));
  CHECK(c.state()(model::kZ) == 0.0);
}

TEST_CASE("fake drone drains its battery in flight - refuses take-off and lands when it is low") {
  FakeDroneSettings settings;
  settings.vehicle.battery_pct = 23.5;
  settings.vehicle.battery_drain_pct_per_min = 60.0;  // 1 %/s
  Client c(settings);
  c.take_off();  // 3 s airborne: 20.5 % left
  CHECK_FALSE(sb::has(c.drone.state_word(), sb::kVbatLow));
  c.fly(1000ms, ref_bits::kFly, Pcmd::hover());
  CHECK(c.drone.vehicle().truth().battery_pct < 20.0);
  CHECK(sb::has(c.drone.state_word(), sb::kVbatLow));
  CHECK(c.drone.vehicle().mode() == VehicleMode::kLanding);
  c.fly(2500ms, ref_bits::kFly, Pcmd::hover());  // still asked to fly
  CHECK(c.drone.vehicle().mode() == VehicleMode::kLanded);
  const double battery = c.drone.vehicle().truth().battery_pct;
  c.fly(1000ms, ref_bits::kFly, Pcmd::hover());
  CHECK(c.drone.vehicle().mode() == VehicleMode::kLanded);  // no take-off on a low battery
  CHECK(c.drone.vehicle().truth().battery_pct == battery);  // no drain on the ground
}

TEST_CASE("fake drone counts malformed and oversized AT datagrams and never acts on them") {
  Client c;
  const std::string junk = "AT*REF=1,abc\rHELLO\rAT*PCMD=2,1,0\r";
  c.drone.on_at_datagram({reinterpret_cast<const std::uint8_t*>(junk.data()), junk.size()}, c.now);
  std::string big(1100, 'A');
  c.drone.on_at_datagram({reinterpret_cast<const std::uint8_t*>(big.data()), big.size()}, c.now);
  CHECK(c.drone.counters().at.datagrams == 2);
  CHECK(c.drone.counters().at.commands == 0);
  CHECK(c.drone.counters().at.rejected_total() == 4);
  CHECK(c.drone.counters().at.rejected_for(quadtrack::ardrone::AtParseStatus::kDatagramTooLarge) ==
        1);
  CHECK_FALSE(c.drone.session_active());
}
