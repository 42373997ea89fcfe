// The session's reconnect after a navdata pause (issue 24), on the virtual
// clock: the link must come back to `ready` and motion must reach the drone
// again, whether the drone kept its configuration over the pause or came back
// in bootstrap, and whether only navdata or both directions stopped. The
// supervisor's side of the same matrix is in test/daemon/test_reconnect_matrix.cpp.
#include <catch2/catch.hpp>
#include <string>

#include "quadtrack/ardrone/at_parser.hpp"
#include "virtual_link.hpp"

namespace {

using namespace std::chrono_literals;
using namespace quadtrack::ardrone;
using quadtrack::sim::FakeDroneSettings;
using quadtrack::sim::VehicleMode;
using quadtrack::test::drone_after_drop;
using quadtrack::test::VirtualLink;
namespace model = quadtrack::model;

SessionSettings session_settings() { return quadtrack::test::loopback_session_settings(); }

model::Control forward(double value) {
  model::Control u = model::Control::Zero();
  u(model::kUf) = value;
  return u;
}

void take_off(VirtualLink& link) {
  REQUIRE(link.run_until([&] { return link.ready(); }, 5000ms));
  link.request(FlightRequest::kTakeoff);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 10000ms));
  REQUIRE(link.truth().mode == VehicleMode::kHovering);
}

// PCMDs with the progressive flag (motion) among the datagrams sent from `from` on.
std::size_t motion_datagrams(const VirtualLink& link, std::size_t from) {
  std::size_t n = 0;
  for (std::size_t i = from; i < link.sent.size(); ++i) {
    AtDatagramReader reader(link.sent[i].text);
    AtCommand command;
    bool motion = false;
    for (AtParseStatus st; (st = reader.next(command)) != AtParseStatus::kEnd;) {
      if (st == AtParseStatus::kOk && command.type == AtCommandType::kPcmd)
        motion |= !command.pcmd().is_hover();
    }
    n += motion ? 1 : 0;
  }
  return n;
}

struct Pause {
  std::chrono::milliseconds length;
  bool both_directions;  // false: navdata only (AT commands still reach the drone)
};

// Flying forward, the link pauses; returns the link once it is back.
void pause_in_flight(VirtualLink& link, const Pause& pause) {
  take_off(link);
  link.set_command(forward(0.3));
  link.run_for(300ms);
  REQUIRE(link.drone->last_pcmd_progressive());
  link.navdata_up = false;
  link.link_up = !pause.both_directions;
  link.run_for(pause.length);
  link.navdata_up = true;
  link.link_up = true;
}

}  // namespace

TEST_CASE("reconnect: a 2.3 s navdata pause in flight - the link is ready again and motion flows") {
  // The reproduction of issue 24: longer than drone.link_lost_ms, shorter than
  // the drone's client drop, so the drone is airborne and still configured
  // when navdata comes back. On a99bbbc the link stayed `configuring` and every
  // PCMD was a hover.
  VirtualLink link(session_settings(), FakeDroneSettings{});
  pause_in_flight(link, {2300ms, false});
  CHECK(link.status().counters.reconnects == 1);
  CHECK(link.drone->counters().clients_dropped == 0);  // it kept us, and its configuration
  CHECK_FALSE(link.drone->bootstrap());
  const std::size_t from = link.sent.size();
  REQUIRE(link.run_until([&] { return link.ready(); }, 1000ms));
  CHECK(link.status().configured);
  CHECK(link.status().error == SessionError::kNone);
  link.run_for(300ms);
  CHECK(link.session->flying_under_command());
  CHECK(motion_datagrams(link, from) > 0);
  CHECK(link.drone->last_pcmd_progressive());
  CHECK(link.truth().mode == VehicleMode::kFlying);
}

TEST_CASE("reconnect: every pause length - kept configuration or bootstrap - one or both ways") {
  const auto length = GENERATE(400ms, 1000ms, 2300ms, 3000ms, 6000ms);
  const bool both = GENERATE(false, true);
  const bool bootstrap_after_drop = GENERATE(false, true);
  CAPTURE(length.count(), both, bootstrap_after_drop);
  VirtualLink link(session_settings(), drone_after_drop(bootstrap_after_drop));
  pause_in_flight(link, {length, both});
  // The drone drops a client it has not heard from for drop_after_ms: after
  // link_lost_ms the session only triggers, so both ways it drops us after
  // 2 s of pause, navdata only after link_lost_ms + 2 s.
  const bool dropped = length > (both ? 2000ms : 4000ms);
  CHECK(link.drone->counters().clients_dropped == (dropped ? 1u : 0u));
  const std::size_t from = link.sent.size();
  REQUIRE(link.run_until([&] { return link.ready(); }, 5000ms));
  CHECK(link.status().configured);
  link.run_for(300ms);
  CHECK(motion_datagrams(link, from) > 0);
  CHECK(link.drone->last_pcmd_progressive());
  CHECK(link.truth().mode == VehicleMode::kFlying);
  CHECK(link.status().error == SessionError::kNone);
  // ... and it lands and takes off again.
  link.set_command(model::Control::Zero(), true);
  link.request(FlightRequest::kLand);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 10000ms));
  CHECK(link.truth().mode == VehicleMode::kLanded);
  link.request(FlightRequest::kTakeoff);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 10000ms));
  CHECK(link.truth().mode == VehicleMode::kHovering);
}

TEST_CASE("reconnect: a drone that rebooted in the air during the pause is configured afresh") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  pause_in_flight(link, {300ms, true});
  link.link_up = false;
  link.navdata_up = false;
  link.drone->reboot(link.now, 1.0, true);  // software restart: bootstrap, ids forgotten
  link.run_for(2500ms);
  link.link_up = true;
  link.navdata_up = true;
  const std::size_t from = link.sent.size();
  REQUIRE(link.run_until([&] { return link.ready(); }, 6000ms));
  CHECK(link.status().configured);
  CHECK_FALSE(link.drone->bootstrap());
  CHECK(link.drone->session_id() == "5174a001");  // the ids were selected again
  link.set_command(forward(0.3));
  link.run_for(300ms);
  CHECK(motion_datagrams(link, from) > 0);
}

TEST_CASE("reconnect: a landed drone keeps its configuration over a pause - take-off works") {
  const auto length = GENERATE(400ms, 2300ms, 6000ms);
  const bool both = GENERATE(false, true);
  const bool bootstrap_after_drop = GENERATE(false, true);
  CAPTURE(length.count(), both, bootstrap_after_drop);
  VirtualLink link(session_settings(), drone_after_drop(bootstrap_after_drop));
  REQUIRE(link.run_until([&] { return link.ready(); }, 5000ms));
  link.navdata_up = false;
  link.link_up = !both;
  link.run_for(length);
  link.navdata_up = true;
  link.link_up = true;
  REQUIRE(link.run_until([&] { return link.ready(); }, 6000ms));
  CHECK(link.truth().mode == VehicleMode::kLanded);
  link.request(FlightRequest::kTakeoff);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 10000ms));
  CHECK(link.truth().mode == VehicleMode::kHovering);
}

TEST_CASE("counters: a corrupt navdata packet is counted once - as rejected and not also as missing") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  REQUIRE(link.run_until([&] { return link.ready(); }, 5000ms));
  link.run_for(500ms);
  const auto& c = link.status().counters;
  const auto rejected = c.navdata.rejected_total();
  const auto missing = c.navdata_missing;
  int corrupted = 0;
  link.tamper_navdata = [&](std::vector<std::uint8_t>& packet) {
    if (corrupted < 3 && packet.size() > 20) {
      packet[packet.size() - 1] ^= 0xff;  // the checksum's last byte
      ++corrupted;
    }
  };
  link.run_for(1000ms);
  link.tamper_navdata = nullptr;
  link.run_for(500ms);
  REQUIRE(corrupted == 3);
  CHECK(c.navdata.rejected_total() - rejected == 3);
  CHECK(c.navdata_missing - missing == 0);
  CHECK(link.ready());
}

TEST_CASE("backlog: poses queued in a 1 s stall give a few AT datagrams - not one per pose") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.set_command(forward(0.2));
  link.run_for(500ms);
  // The flight thread stalls for 1 s: 100 poses queue up in the socket
  // (and navdata). Then it handles them all within 10 ms, a tick each.
  link.session_stalled = true;
  link.run_for(1000ms);
  link.session_stalled = false;
  const auto deferred = link.status().counters.at_sends_deferred;
  std::size_t datagrams = 0;
  for (int pose = 0; pose < 100; ++pose) {
    datagrams += link.send_now(forward(0.2));
    link.now += 100us;
  }
  INFO("AT datagrams for 100 queued poses: " << datagrams);
  CHECK(datagrams >= 1);  // the newest command goes out
  CHECK(datagrams <= 3);  // drone.min_at_interval_ms = 5: 10 ms of handling
  CHECK(link.status().counters.at_sends_deferred - deferred >= 97);
  // At the control rate (a pose every 10 ms) every tick sends.
  std::size_t steady = 0;
  for (int pose = 0; pose < 20; ++pose) {
    link.now += 10ms;
    steady += link.send_now(forward(0.2)) > 0 ? 1 : 0;
  }
  CHECK(steady == 20);
}
