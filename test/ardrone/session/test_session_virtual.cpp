// The session against the fake drone, joined in memory on a virtual clock:
// deterministic, and free to wait out the drone's 2 s watchdog.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "quadtrack/ardrone/at_parser.hpp"
#include "quadtrack/ardrone/navdata_encoder.hpp"
#include "quadtrack/ardrone/navdata_state.hpp"
#include "virtual_link.hpp"

namespace {

using namespace std::chrono_literals;
using quadtrack::test::VirtualLink;
using namespace quadtrack::ardrone;
using quadtrack::sim::FakeDroneSettings;
using quadtrack::sim::VehicleMode;
namespace model = quadtrack::model;

SessionSettings session_settings() {
  SessionSettings s;
  s.host = "127.0.0.1";  // not used in memory; never the real drone's address
  return s;
}

model::Control axis(int index, double value) {
  model::Control u = model::Control::Zero();
  u(index) = value;
  return u;
}

bool contains(const std::string& text, std::string_view part) {
  return text.find(part) != std::string::npos;
}

void connect(VirtualLink& link) {
  REQUIRE(link.run_until([&] { return link.ready(); }, 5000ms));
  REQUIRE(link.status().configured);
}

void take_off(VirtualLink& link) {
  connect(link);
  const auto id = link.request(FlightRequest::kTakeoff);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 10000ms));
  REQUIRE(link.status().request_id == id);
  REQUIRE(link.truth().mode == VehicleMode::kHovering);
}

// Holds `u` for `duration`, then hovers for 1.5 s; returns the state change over the move.
model::State move(VirtualLink& link, const model::Control& u, std::chrono::milliseconds duration) {
  const model::State before = link.truth().state;
  link.set_command(u);
  link.run_for(duration);
  const model::State after = link.truth().state;
  link.set_command(model::Control::Zero(), true);
  link.run_for(1500ms);
  return after - before;
}

}  // namespace

TEST_CASE("session reads navdata first - then configures the drone one CONFIG at a time") {
  SessionSettings s = session_settings();
  s.limits.euler_angle_max = 0.3;
  s.limits.control_vz_max = 1.0;
  s.limits.control_yaw = 2.0;
  s.limits.altitude_max = 2.5;
  s.limits.outdoor = true;
  VirtualLink link(s, FakeDroneSettings{});
  connect(link);

  // Nothing went to the AT port before a navdata packet was read.
  REQUIRE_FALSE(link.sent.empty());
  CHECK(link.drone->counters().triggers >= 1);
  CHECK(link.sent.front().text.starts_with("AT*REF=1,290717696\rAT*PCMD=2,0,0,0,0,0\r"));

  // Every CONFIG went alone, right after CONFIG_IDS with our ids, and was applied.
  int configs = 0;
  for (const auto& d : link.sent) {
    if (!contains(d.text, "AT*CONFIG=")) continue;
    ++configs;
    CHECK(d.text.starts_with("AT*CONFIG_IDS="));
    CHECK(contains(d.text, "\"5174a001\",\"5174a002\",\"5174a003\""));
    CHECK(d.text.find("AT*CONFIG=") == d.text.rfind("AT*CONFIG="));
  }
  CHECK(configs == 10);
  // navdata_demo first: the drone leaves bootstrap before anything else.
  const auto first_config = std::find_if(link.sent.begin(), link.sent.end(), [](const auto& d) {
    return contains(d.text, "AT*CONFIG=");
  });
  REQUIRE(first_config != link.sent.end());
  CHECK(contains(first_config->text, "\"general:navdata_demo\""));
  CHECK(link.drone->counters().configs_applied == 10);
  CHECK(link.drone->counters().configs_ignored == 0);
  CHECK(link.drone->session_id() == "5174a001");
  CHECK_FALSE(link.drone->bootstrap());
  CHECK(link.drone->demo_mode());
  const auto& limits = link.drone->vehicle().limits();
  CHECK(limits.euler_angle_max == Approx(0.3));
  CHECK(limits.control_vz_max == Approx(1.0));
  CHECK(limits.control_yaw == Approx(2.0));
  CHECK(limits.altitude_max == Approx(2.5));
  CHECK(limits.outdoor);
  CHECK_FALSE(limits.flight_without_shell);

  // One owner of the counter: every command numbered +1 from 1, none refused.
  std::uint32_t expected = 1;
  for (const auto& d : link.sent) {
    AtDatagramReader reader(d.text);
    AtCommand command;
    for (AtParseStatus st; (st = reader.next(command)) != AtParseStatus::kEnd;) {
      REQUIRE(st == AtParseStatus::kOk);
      CHECK(command.sequence == expected);
      ++expected;
    }
  }
  CHECK(link.drone->counters().sequence_rejected == 0);

  // COMWDG cleared the watchdog bit; navdata arrives at the demo rate.
  link.run_for(2000ms);
  CHECK_FALSE(state_bits::has(link.status().navdata.state, state_bits::kComWatchdog));
  CHECK(link.status().counters.comwdg_sent >= 1);
  CHECK(link.status().counters.navdata_rate_hz == Approx(15.0).margin(1.0));
  CHECK(link.status().counters.navdata_stale == 0);
  CHECK(link.status().counters.navdata_missing == 0);
  CHECK(link.status().error == SessionError::kNone);
}

TEST_CASE("session takes off - hovers - moves on each axis the way u says - and lands") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  CHECK(link.truth().state(model::kZ) == Approx(1.0));
  CHECK(link.status().ref_takeoff);
  // Flat trim on the ground, before the first REF with the take-off bit.
  std::size_t first_ftrim = link.sent.size();
  std::size_t first_takeoff = link.sent.size();
  for (std::size_t i = 0; i < link.sent.size(); ++i) {
    if (contains(link.sent[i].text, "AT*FTRIM=")) first_ftrim = std::min(first_ftrim, i);
    if (contains(link.sent[i].text, ",290718208\r")) first_takeoff = std::min(first_takeoff, i);
  }
  CHECK(first_ftrim < first_takeoff);
  CHECK(link.drone->counters().ftrims == SessionCore::kFtrimTicks);

  // Hover: the drone holds position.
  const model::State hover = move(link, model::Control::Zero(), 0ms);
  CHECK(hover.head<3>().norm() < 1e-9);

  const model::State forward = move(link, axis(model::kUf, 0.5), 1000ms);
  CHECK(forward(model::kX) > 0.2);
  CHECK(std::abs(forward(model::kY)) < 0.01);
  // The wire shows pitch -0.5 (nose down) for u_f = +0.5.
  bool pitch_seen = false;
  for (const auto& d : link.sent) pitch_seen |= contains(d.text, ",1,0,-1090519040,0,0\r");
  CHECK(pitch_seen);

  const model::State left = move(link, axis(model::kUs, 0.5), 1000ms);
  CHECK(left(model::kY) > 0.2);
  CHECK(std::abs(left(model::kX)) < 0.2);  // only the braking of the forward move

  const model::State up = move(link, axis(model::kUz, 0.5), 1000ms);
  CHECK(up(model::kZ) > 0.3);

  const model::State ccw = move(link, axis(model::kUpsi, 0.5), 1000ms);
  CHECK(ccw(model::kPsi) > 0.5);
  CHECK(link.status().navdata.demo.psi_mdeg < -20000.0f);  // navdata heading is clockwise

  const auto id = link.request(FlightRequest::kLand);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 10000ms));
  CHECK(link.status().request_id == id);
  CHECK(link.truth().mode == VehicleMode::kLanded);
  CHECK(link.truth().state(model::kZ) == 0.0);
  CHECK_FALSE(link.status().ref_takeoff);
  CHECK(link.status().error == SessionError::kNone);
  CHECK(link.drone->counters().ftrim_in_flight == 0);
}

TEST_CASE("session connecting to a drone that is flying keeps it flying") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.restart_session();  // the daemon restarted
  const std::size_t first = link.sent.size();
  bool stayed_up = true;
  REQUIRE(link.run_until(
      [&] {
        stayed_up &= link.truth().mode == VehicleMode::kHovering;
        return link.ready();
      },
      5000ms));
  REQUIRE(link.sent.size() > first);
  CHECK(link.sent[first].text.starts_with("AT*REF=1,290718208\r"));  // take-off bit kept
  link.run_for(3000ms);
  CHECK(stayed_up);
  CHECK(link.truth().mode == VehicleMode::kHovering);
  CHECK(link.truth().state(model::kZ) == Approx(1.0));
  CHECK(link.status().ref_takeoff);
}

TEST_CASE("a stalled session: the drone hovers - drops it after 2 s - and the session recovers") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.set_command(axis(model::kUf, 0.5));
  link.run_for(1000ms);
  REQUIRE(link.truth().mode == VehicleMode::kFlying);

  link.session_stalled = true;  // its thread blocks: no ticks, no reads
  link.run_for(1500ms);
  CHECK(link.truth().mode == VehicleMode::kHovering);  // the held PCMD lapsed
  CHECK(std::abs(link.truth().state(model::kVx)) < 0.01);
  CHECK(link.drone->counters().clients_dropped == 0);
  link.run_for(600ms);  // 2.1 s without commands
  CHECK(link.drone->counters().clients_dropped == 1);
  CHECK_FALSE(link.drone->streaming());
  CHECK(link.truth().mode == VehicleMode::kHovering);  // dropped, still in the air

  link.run_for(400ms);
  link.session_stalled = false;
  // The drone went back to bootstrap for its new client: the session notices
  // (navdata renumbered from 1) and runs the start-up again.
  REQUIRE(link.run_until([&] { return link.status().counters.reconnects >= 1 && link.ready(); },
                         6000ms));
  CHECK(link.status().configured);
  CHECK(link.status()
            .counters.errors_by_kind[static_cast<std::size_t>(SessionError::kDroneRestarted)] >= 1);
  CHECK(link.status().error == SessionError::kNone);  // recovered: it no longer stands
  CHECK(link.drone->streaming());
  CHECK_FALSE(link.drone->bootstrap());
  CHECK(link.drone->vehicle().airborne());
  CHECK(link.status().ref_takeoff);
  const model::State forward = move(link, axis(model::kUf, 0.5), 1000ms);
  CHECK(forward(model::kX) > 0.2);  // commands are accepted again
}

TEST_CASE("session link loss: hover and re-trigger - then re-establish without landing") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.set_command(axis(model::kUf, 0.3));
  link.navdata_up = false;  // navdata stops, commands still arrive
  link.run_for(400ms);
  CHECK(link.status().degraded);
  CHECK(link.status().pcmd_hover);  // no motion on a blind link
  CHECK(link.status().ref_takeoff);
  const auto triggers = link.status().counters.triggers_sent;
  link.run_for(400ms);
  CHECK(link.status().counters.triggers_sent > triggers);

  link.link_up = false;  // and then nothing gets through
  link.run_for(2000ms);
  CHECK(link.status().link == LinkState::kConnecting);
  CHECK(link.status().counters.reconnects == 1);
  link.run_for(500ms);
  CHECK(link.drone->counters().clients_dropped == 1);

  link.link_up = true;
  link.navdata_up = true;
  REQUIRE(link.run_until([&] { return link.ready(); }, 6000ms));
  CHECK(link.status().configured);
  CHECK(link.truth().mode == VehicleMode::kHovering);
  CHECK(link.status().ref_takeoff);
}

TEST_CASE("session does not take off a drone that rebooted while the link was down") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.link_up = false;
  link.run_for(3000ms);  // rebooting takes a while
  link.reboot_drone();
  link.link_up = true;
  bool stayed_down = true;
  REQUIRE(link.run_until(
      [&] {
        stayed_down &= link.truth().mode == VehicleMode::kLanded;
        return link.ready();
      },
      6000ms));
  link.run_for(1000ms);
  CHECK(stayed_down);
  CHECK(link.truth().mode == VehicleMode::kLanded);
  CHECK_FALSE(link.status().ref_takeoff);
  CHECK(link.status().configured);  // the bootstrap handshake ran again
}

TEST_CASE("session enters emergency and clears it with a single REF bit 8 edge each") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.request(FlightRequest::kEmergency);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 2000ms));
  CHECK(link.truth().mode == VehicleMode::kEmergency);
  CHECK(state_bits::has(link.status().navdata.state, state_bits::kEmergency));
  CHECK_FALSE(link.status().ref_takeoff);
  CHECK_FALSE(link.status().ref_emergency);  // dropped once navdata showed bit 31
  link.run_for(1000ms);
  CHECK(link.truth().state(model::kZ) == 0.0);  // fell

  link.request(FlightRequest::kClearEmergency);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 2000ms));
  CHECK(link.truth().mode == VehicleMode::kLanded);
  CHECK_FALSE(state_bits::has(link.status().navdata.state, state_bits::kEmergency));
  CHECK(link.drone->counters().emergency_toggles == 2);
  CHECK(link.status().error == SessionError::kNone);

  // Not in emergency: a clear request is refused and bit 8 is never sent.
  const std::size_t first = link.sent.size();
  link.request(FlightRequest::kClearEmergency);
  link.run_for(500ms);
  CHECK(link.status().request_state == RequestState::kFailed);
  CHECK(link.status().error == SessionError::kNotInEmergency);
  for (std::size_t i = first; i < link.sent.size(); ++i)
    CHECK_FALSE(contains(link.sent[i].text, ",290717952\r"));
  CHECK(link.drone->counters().emergency_toggles == 2);
}

TEST_CASE("session refuses take-off on a low battery and names the fault bit") {
  FakeDroneSettings d;
  d.vehicle.battery_pct = 15.0;
  VirtualLink link(session_settings(), d);
  connect(link);
  link.request(FlightRequest::kTakeoff);
  link.run_for(500ms);
  CHECK(link.status().request_state == RequestState::kFailed);
  CHECK(link.status().error == SessionError::kTakeoffRefused);
  CHECK(state_bits::has(link.status().error_state, state_bits::kVbatLow));
  CHECK(contains(describe_error(link.status()), std::string(state_bit_name(15))));
  CHECK(contains(describe_error(link.status()), "landed"));
  CHECK(link.truth().mode == VehicleMode::kLanded);
  CHECK_FALSE(link.status().ref_takeoff);
}

TEST_CASE("session notices the drone landing by itself and does not take off again") {
  FakeDroneSettings d;
  d.vehicle.battery_pct = 24.0;
  d.vehicle.battery_drain_pct_per_min = 60.0;  // 1 %/s: low 4 s after the take-off starts
  SessionSettings s = session_settings();
  s.min_takeoff_battery_pct = 20;
  VirtualLink link(s, d);
  take_off(link);
  REQUIRE(link.run_until([&] { return link.status().error == SessionError::kUnexpectedLanding; },
                         5000ms));
  CHECK_FALSE(link.status().ref_takeoff);
  link.run_for(4000ms);
  CHECK(link.truth().mode == VehicleMode::kLanded);
}

TEST_CASE("session reports a CONFIG that is never acknowledged by its key - and refuses take-off") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  link.at_filter = [](std::string_view text) {
    return !contains(std::string(text), "altitude_max");
  };
  // A distinct state: streaming, but not ready.
  REQUIRE(link.run_until([&] { return link.status().link == LinkState::kConfigFailed; }, 8000ms));
  CHECK_FALSE(link.ready());
  CHECK_FALSE(link.status().configured);
  CHECK(link.status().error == SessionError::kConfigNotAcknowledged);
  REQUIRE(link.status().error_key != nullptr);
  CHECK(std::string(link.status().error_key) == "control:altitude_max");
  CHECK(link.status().counters.config_retries == 2);
  link.request(FlightRequest::kTakeoff);
  link.run_for(200ms);
  CHECK(link.status().request_state == RequestState::kFailed);
  // The refusal says why: the configuration failed, naming the key.
  CHECK(link.status().error == SessionError::kConfigNotAcknowledged);
  REQUIRE(link.status().error_key != nullptr);
  CHECK(std::string(link.status().error_key) == "control:altitude_max");
  CHECK(link.truth().mode == VehicleMode::kLanded);
}

TEST_CASE("session configures a drone on which another tool left a multi-config session") {
  FakeDroneSettings d;
  d.initial_session_id = "deadbeef";
  SessionSettings s = session_settings();
  s.limits.altitude_max = 2.5;
  VirtualLink link(s, d);
  connect(link);
  CHECK(link.drone->session_id() == "5174a001");
  CHECK(link.drone->vehicle().limits().altitude_max == Approx(2.5));
  // navdata_demo, sent first, is ignored once under the other tool's session,
  // then acknowledged after our ids were selected.
  CHECK(link.drone->counters().configs_ignored == 1);
  CHECK_FALSE(link.drone->bootstrap());
  CHECK(link.status().configured);
}

TEST_CASE("session decays a stale setpoint to hover") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.refresh_command = false;  // the control loop stops setting commands
  link.set_command(axis(model::kUf, 0.5));
  link.run_for(100ms);
  CHECK_FALSE(link.status().pcmd_hover);
  link.run_for(300ms);
  CHECK(link.status().pcmd_hover);
  CHECK(link.sent.back().text.find(",0,0,0,0,0\r") != std::string::npos);
}

namespace {
// A SessionCore fed hand-built demo packets (landed), one every 66 ms.
struct NavdataFeed {
  explicit NavdataFeed(std::uint32_t state_word) : state(state_word) {
    demo.ctrl_state = make_ctrl_state(CtrlState::kLanded);
    core.start(now);
  }
  void operator()(std::uint32_t seq) {
    now += 66ms;
    core.on_navdata(writer.demo_packet(state, seq, demo), now);
  }
  SessionCore core{session_settings()};
  quadtrack::TimePoint now = quadtrack::TimePoint{} + 1000s;
  NavdataWriter writer;
  NavdataDemo demo;
  std::uint32_t state;
};
}  // namespace

TEST_CASE("session drops a duplicated navdata packet also while the com watchdog bit is set") {
  // Bit 30 set: ARDroneTool accepts any number next (the drone may renumber)...
  NavdataFeed feed(state_bits::kNavdataDemo | state_bits::kComWatchdog);
  const SessionCore& core = feed.core;
  feed(10);
  REQUIRE(core.status().link == LinkState::kConfiguring);
  feed(11);
  feed(11);  // ...but the same number again is a copy of the packet just used
  CHECK(core.status().counters.navdata_stale == 1);
  feed(12);
  CHECK(core.status().counters.navdata_stale == 1);
  CHECK(core.status().navdata.sequence == 12);
}

TEST_CASE(
    "session counts rejected - stale and missing navdata - and re-establishes on renumbering") {
  NavdataFeed feed(state_bits::kNavdataDemo);
  SessionCore& core = feed.core;
  NavdataWriter& writer = feed.writer;
  const std::uint32_t state = feed.state;
  const NavdataDemo& demo = feed.demo;
  quadtrack::TimePoint& now = feed.now;
  feed(10);
  REQUIRE(core.status().link == LinkState::kConfiguring);
  feed(11);
  feed(11);  // duplicate
  feed(9);   // reordered
  feed(14);  // 12 and 13 lost
  const auto& c = core.status().counters;
  CHECK(c.navdata.accepted == 5);
  CHECK(c.navdata_stale == 2);
  CHECK(c.navdata_missing == 2);
  CHECK(core.status().navdata.sequence == 14);

  auto packet = writer.demo_packet(state, 15, demo);
  std::vector<std::uint8_t> bad(packet.begin(), packet.end());
  bad[40] ^= 0x01;  // a flipped bit: the checksum catches it
  core.on_navdata(bad, now);
  core.on_navdata(std::span<const std::uint8_t>(bad.data(), 10), now);
  CHECK(c.navdata.rejected_for(NavdataError::kBadChecksum) == 1);
  CHECK(c.navdata.rejected_for(NavdataError::kTruncated) == 1);
  CHECK(core.status().navdata.sequence == 14);

  // The drone numbers from 1 again (rebooted, or a new link): after a few such
  // packets the session starts over instead of dropping the stream for ever.
  for (std::uint32_t seq = 1; seq <= SessionCore::kRenumberedAfterStalePackets; ++seq) feed(seq);
  CHECK(core.status().counters.reconnects == 1);
  CHECK(core.status().error == SessionError::kDroneRestarted);
  CHECK(core.status().navdata.sequence == SessionCore::kRenumberedAfterStalePackets);
  feed(SessionCore::kRenumberedAfterStalePackets + 1);
  CHECK(core.status().navdata.sequence == SessionCore::kRenumberedAfterStalePackets + 1);
}

TEST_CASE("session reports no navdata after connect_timeout_ms and keeps triggering") {
  SessionSettings s = session_settings();
  s.connect_timeout_ms = 1000;
  SessionCore core(s);
  quadtrack::TimePoint now = quadtrack::TimePoint{} + 1000s;
  core.start(now);
  SessionOutput out;
  int triggers = 0;
  for (int i = 0; i < 100; ++i) {  // 3 s of ticks, no drone
    core.update(now, SessionCommand{}, now, out);
    triggers += out.send_trigger ? 1 : 0;
    CHECK(out.at_count == 0);  // never an AT command before navdata
    now += 30ms;
  }
  CHECK(core.status().error == SessionError::kNoNavdata);
  CHECK(core.status().link == LinkState::kConnecting);
  CHECK(triggers == Approx(15).margin(1));  // every 200 ms (210 on a 30 ms tick)
}

TEST_CASE("session asks for full navdata when navdata_demo is false") {
  SessionSettings s = session_settings();
  s.navdata_demo = false;
  VirtualLink link(s, FakeDroneSettings{});
  connect(link);
  CHECK_FALSE(link.drone->demo_mode());
  link.run_for(2000ms);
  const SessionStatus& st = link.status();
  CHECK_FALSE(state_bits::has(st.navdata.state, state_bits::kNavdataDemo));
  CHECK(st.navdata.has_demo);
  CHECK(st.navdata.has_time);
  CHECK(st.navdata.option_count == 29);  // 28 data blocks and the checksum
  CHECK(st.counters.navdata_rate_hz == Approx(200.0).margin(5.0));
  CHECK(st.counters.navdata_stale == 0);
}

TEST_CASE("session times out a take-off the drone never starts - and clears the take-off bit") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  connect(link);
  // The drone never hears a take-off (its REF datagrams are lost).
  link.at_filter = [](std::string_view text) {
    return text.find(",290718208\r") == std::string_view::npos;
  };
  link.request(FlightRequest::kTakeoff);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kFailed; }, 5000ms));
  CHECK(link.status().error == SessionError::kTakeoffTimeout);
  CHECK(link.status().error_ctrl_major == static_cast<std::uint16_t>(CtrlState::kLanded));
  CHECK_FALSE(link.status().ref_takeoff);
  CHECK(contains(describe_error(link.status()), "takeoff_timeout (ctrl_state landed"));
  CHECK(link.truth().mode == VehicleMode::kLanded);
}

TEST_CASE("session times out a landing the drone does not perform") {
  SessionSettings s = session_settings();
  s.land_timeout_ms = 1000;  // fails before the deaf drone drops the client (2 s)
  VirtualLink link(s, FakeDroneSettings{});
  take_off(link);
  // The drone never hears the land (REF without bit 9 lost): it holds its last REF.
  link.at_filter = [](std::string_view text) {
    return text.find(",290717696\r") == std::string_view::npos;
  };
  link.request(FlightRequest::kLand);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kFailed; }, 4000ms));
  CHECK(link.status().error == SessionError::kLandTimeout);
  CHECK(link.status().error_ctrl_major == static_cast<std::uint16_t>(CtrlState::kHovering));
  CHECK_FALSE(link.status().ref_takeoff);  // still asking it to land
  link.at_filter = nullptr;
  REQUIRE(link.run_until([&] { return link.truth().mode == VehicleMode::kLanded; }, 5000ms));
}

TEST_CASE("session keeps a land request across a reconnect") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.link_up = false;  // the link goes before the land gets through
  link.request(FlightRequest::kLand);
  link.run_for(3000ms);
  CHECK(link.status().link == LinkState::kConnecting);
  CHECK(link.truth().mode == VehicleMode::kHovering);  // the drone's watchdog: it hovers
  link.link_up = true;
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 8000ms));
  CHECK(link.truth().mode == VehicleMode::kLanded);
  CHECK_FALSE(link.status().ref_takeoff);
}

// ---- Each branch of the state machine, by name ------------------------------

namespace {

// PCMD arguments as sent: ",<flag>,<roll>,<pitch>,<gaz>,<yaw>\r" after the number.
bool sends_motion(const std::string& text) {
  AtDatagramReader reader(text);
  AtCommand command;
  bool motion = false;
  for (AtParseStatus st; (st = reader.next(command)) != AtParseStatus::kEnd;) {
    if (st == AtParseStatus::kOk && command.type == AtCommandType::kPcmd)
      motion |= !command.pcmd().is_hover();
  }
  return motion;
}

// Datagrams with motion in sent[from, to) (to: the end by default).
std::size_t count_motion(const VirtualLink& link, std::size_t from, std::size_t to = SIZE_MAX) {
  std::size_t n = 0;
  for (std::size_t i = from; i < std::min(to, link.sent.size()); ++i)
    n += sends_motion(link.sent[i].text) ? 1 : 0;
  return n;
}

std::vector<std::string> config_keys(const VirtualLink& link, std::size_t from) {
  std::vector<std::string> keys;
  for (std::size_t i = from; i < link.sent.size(); ++i) {
    AtDatagramReader reader(link.sent[i].text);
    AtCommand command;
    for (AtParseStatus st; (st = reader.next(command)) != AtParseStatus::kEnd;) {
      if (st == AtParseStatus::kOk && command.type == AtCommandType::kConfig)
        keys.emplace_back(command.config_key());
    }
  }
  return keys;
}

bool done(const VirtualLink& link) { return link.status().request_state == RequestState::kDone; }
bool failed(const VirtualLink& link) {
  return link.status().request_state == RequestState::kFailed;
}
std::uint32_t errors_of(const VirtualLink& link, SessionError e) {
  return link.status().counters.errors_by_kind[static_cast<std::size_t>(e)];
}

}  // namespace

TEST_CASE("branch take-off and landing: position hold while they run whatever the command") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  connect(link);
  link.set_command(axis(model::kUf, 0.5));  // the control loop asks for motion throughout
  const std::size_t before_takeoff = link.sent.size();
  link.request(FlightRequest::kTakeoff);
  REQUIRE(link.run_until([&] { return done(link); }, 10000ms));
  // The tick that saw HOVERING confirmed the take-off and may move: not before.
  CHECK(count_motion(link, before_takeoff, link.sent.size() - 1) == 0);
  link.run_for(300ms);
  CHECK(count_motion(link, before_takeoff) > 0);  // flying under command: it moves

  const std::size_t before_land = link.sent.size();
  link.request(FlightRequest::kLand);
  REQUIRE(link.run_until([&] { return done(link); }, 10000ms));
  CHECK(count_motion(link, before_land) == 0);
  CHECK(link.truth().mode == VehicleMode::kLanded);
}

TEST_CASE("branch connect to a drone taking off: position hold until it hovers") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  connect(link);
  link.request(FlightRequest::kTakeoff);
  REQUIRE(link.run_until([&] { return link.truth().mode == VehicleMode::kTakingOff; }, 2000ms));
  link.restart_session();
  link.set_command(axis(model::kUf, 0.5));
  const std::size_t first = link.sent.size();
  REQUIRE(link.run_until([&] { return link.truth().mode == VehicleMode::kHovering; }, 5000ms));
  CHECK(link.status().ref_takeoff);  // adopted: it keeps flying
  CHECK(count_motion(link, first) == 0);
  link.run_for(500ms);
  CHECK(count_motion(link, first) > 0);
}

TEST_CASE("branch unexpected emergency while flying: the take-off bit is cleared") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.drone->fail_emergency();  // a motor cut out
  REQUIRE(link.run_until([&] { return link.status().error == SessionError::kUnexpectedEmergency; },
                         1000ms));
  CHECK_FALSE(link.status().ref_takeoff);
  CHECK(errors_of(link, SessionError::kUnexpectedEmergency) == 1);
  link.run_for(1000ms);  // it fell
  const std::size_t first = link.sent.size();
  link.request(FlightRequest::kClearEmergency);
  REQUIRE(link.run_until([&] { return done(link); }, 2000ms));
  link.run_for(2000ms);
  CHECK(link.truth().mode == VehicleMode::kLanded);  // cleared, and not taken off again
  for (std::size_t i = first; i < link.sent.size(); ++i)
    CHECK_FALSE(contains(link.sent[i].text, ",290718208\r"));
}

TEST_CASE("branch unexpected emergency during take-off: the request fails and the bit is cleared") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  connect(link);
  link.request(FlightRequest::kTakeoff);
  REQUIRE(link.run_until([&] { return link.truth().mode == VehicleMode::kTakingOff; }, 2000ms));
  link.drone->fail_emergency();
  REQUIRE(link.run_until([&] { return failed(link); }, 1000ms));
  CHECK(link.status().error == SessionError::kUnexpectedEmergency);
  CHECK_FALSE(link.status().ref_takeoff);
}

TEST_CASE("branch unexpected emergency during landing: the request fails") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.request(FlightRequest::kLand);
  REQUIRE(link.run_until([&] { return link.truth().mode == VehicleMode::kLanding; }, 2000ms));
  link.drone->fail_emergency();
  REQUIRE(link.run_until([&] { return failed(link); }, 1000ms));
  CHECK(link.status().error == SessionError::kUnexpectedEmergency);
  CHECK_FALSE(link.status().ref_takeoff);
}

TEST_CASE("branch emergency requested while the link is down: sent once navdata is back") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.link_up = false;
  link.run_for(100ms);
  link.request(FlightRequest::kEmergency);
  link.run_for(3000ms);  // degraded, then lost: the session re-establishes
  CHECK(link.status().counters.reconnects == 1);
  CHECK(link.status().error == SessionError::kLinkLost);
  CHECK(link.truth().mode == VehicleMode::kHovering);  // the drone never heard it
  link.link_up = true;
  REQUIRE(link.run_until([&] { return done(link); }, 5000ms));
  CHECK(link.status().request == FlightRequest::kEmergency);
  CHECK(link.truth().mode == VehicleMode::kEmergency);
  CHECK(errors_of(link, SessionError::kEmergencyTimeout) == 0);
}

TEST_CASE("branch emergency requested just before the link is lost: kept across the reconnect") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.link_up = false;
  link.run_for(1500ms);  // degraded, 0.5 s before link_lost_ms
  link.request(FlightRequest::kEmergency);
  link.run_for(1500ms);
  CHECK(link.status().counters.reconnects == 1);
  link.link_up = true;
  REQUIRE(link.run_until([&] { return done(link); }, 5000ms));
  CHECK(link.truth().mode == VehicleMode::kEmergency);
}

TEST_CASE("branch emergency then land in one tick: the emergency is sent") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.request(FlightRequest::kEmergency);
  link.request(FlightRequest::kLand);  // no tick in between
  REQUIRE(link.run_until([&] { return done(link); }, 2000ms));
  CHECK(link.status().request == FlightRequest::kEmergency);
  CHECK(link.truth().mode == VehicleMode::kEmergency);
  CHECK(link.status().counters.requests_superseded == 1);
  // A request while the emergency is still in progress does not undo it either.
  VirtualLink second(session_settings(), FakeDroneSettings{});
  take_off(second);
  second.request(FlightRequest::kEmergency);
  second.run_for(31ms);  // begun: REF bit 8 sent
  second.request(FlightRequest::kClearEmergency);
  REQUIRE(second.run_until([&] { return done(second); }, 2000ms));
  CHECK(second.status().request == FlightRequest::kEmergency);
  CHECK(second.truth().mode == VehicleMode::kEmergency);
}

TEST_CASE("branch take-off refused while the drone is landing") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.request(FlightRequest::kLand);
  REQUIRE(link.run_until([&] { return link.truth().mode == VehicleMode::kLanding; }, 2000ms));
  link.request(FlightRequest::kTakeoff);
  link.run_for(300ms);
  CHECK(failed(link));
  CHECK(link.status().error == SessionError::kTakeoffRefused);
  CHECK_FALSE(link.status().ref_takeoff);
  REQUIRE(link.run_until([&] { return link.truth().mode == VehicleMode::kLanded; }, 5000ms));
  link.run_for(1000ms);
  CHECK(link.truth().mode == VehicleMode::kLanded);
}

TEST_CASE("branch take-off refused below min_takeoff_battery_pct") {
  FakeDroneSettings d;
  d.vehicle.battery_pct = 25.0;  // above the drone's own low-battery bit (20 %)
  SessionSettings s = session_settings();
  REQUIRE(s.min_takeoff_battery_pct == 30);
  VirtualLink link(s, d);
  connect(link);
  REQUIRE_FALSE(state_bits::has(link.status().navdata.state, state_bits::kVbatLow));
  link.request(FlightRequest::kTakeoff);
  link.run_for(500ms);
  CHECK(failed(link));
  CHECK(link.status().error == SessionError::kBatteryLow);
  CHECK(link.truth().mode == VehicleMode::kLanded);
  CHECK_FALSE(link.status().ref_takeoff);

  s.min_takeoff_battery_pct = 20;
  VirtualLink lower(s, d);
  take_off(lower);
  CHECK(lower.status().error == SessionError::kNone);
}

TEST_CASE("branch emergency timeout: bit 31 never shows and REF bit 8 is released") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.at_filter = [](std::string_view text) {
    return text.find(",290717952\r") == std::string_view::npos;  // REF with bit 8 lost
  };
  link.request(FlightRequest::kEmergency);
  REQUIRE(link.run_until([&] { return failed(link); }, 3000ms));
  CHECK(link.status().error == SessionError::kEmergencyTimeout);
  CHECK_FALSE(link.status().ref_emergency);
  CHECK(link.truth().mode != VehicleMode::kEmergency);
}

TEST_CASE("branch emergency clear timeout: bit 31 stays and REF bit 8 is released") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.request(FlightRequest::kEmergency);
  REQUIRE(link.run_until([&] { return done(link); }, 2000ms));
  link.run_for(1000ms);
  link.at_filter = [](std::string_view text) {
    return text.find(",290717952\r") == std::string_view::npos;
  };
  link.request(FlightRequest::kClearEmergency);
  REQUIRE(link.run_until([&] { return failed(link); }, 3000ms));
  CHECK(link.status().error == SessionError::kEmergencyClearTimeout);
  CHECK_FALSE(link.status().ref_emergency);
  CHECK(link.truth().mode == VehicleMode::kEmergency);
}

TEST_CASE("branch link lost: reported then cleared once the link is configured again") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.link_up = false;
  link.run_for(2100ms);
  CHECK(link.status().error == SessionError::kLinkLost);
  CHECK(link.status().link == LinkState::kConnecting);
  link.link_up = true;
  REQUIRE(link.run_until([&] { return link.ready(); }, 6000ms));
  CHECK(link.status().error == SessionError::kNone);
  CHECK(errors_of(link, SessionError::kLinkLost) == 1);
}

TEST_CASE("branch a confirmed landing clears the standing error") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.request(FlightRequest::kClearEmergency);  // refused: not in emergency
  link.run_for(100ms);
  REQUIRE(link.status().error == SessionError::kNotInEmergency);
  link.request(FlightRequest::kLand);
  REQUIRE(link.run_until([&] { return done(link); }, 10000ms));
  CHECK(link.status().error == SessionError::kNone);
  CHECK(errors_of(link, SessionError::kNotInEmergency) == 1);
}

TEST_CASE("branch reconnect in the air: no flight-mode key and only what is needed") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  // The link goes for longer than the drone keeps a client: it drops us and
  // goes back to bootstrap, still flying.
  link.link_up = false;
  link.run_for(2500ms);
  const std::size_t first = link.sent.size();
  link.link_up = true;
  REQUIRE(link.run_until([&] { return link.ready(); }, 6000ms));
  // Back in bootstrap it may have restarted and lost our multi-config
  // session (and the limits in it): navdata_demo, then the ids and limits
  // again; never a flight-mode key in the air.
  CHECK(config_keys(link, first) ==
        std::vector<std::string>{"general:navdata_demo", "custom:session_id", "custom:profile_id",
                                 "custom:application_id", "control:euler_angle_max",
                                 "control:control_vz_max", "control:control_yaw",
                                 "control:altitude_max"});
  CHECK(link.status().configured);
  CHECK_FALSE(link.drone->bootstrap());

  // A new session (the daemon restarted) does not know what the drone holds:
  // ids and limits again, still never the flight mode in the air.
  link.restart_session();
  const std::size_t second = link.sent.size();
  REQUIRE(link.run_until([&] { return link.ready(); }, 6000ms));
  const std::vector<std::string> keys = config_keys(link, second);
  CHECK(keys.size() == 7);
  for (const auto& key : keys) {
    CHECK(key != "control:outdoor");
    CHECK(key != "control:flight_without_shell");
    CHECK(key != "general:navdata_demo");  // already in demo mode
  }
  CHECK(link.truth().mode == VehicleMode::kHovering);
}

TEST_CASE("branch stop: the last AT command is a hover PCMD") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.set_command(axis(model::kUf, 0.5));
  link.run_for(300ms);
  REQUIRE(sends_motion(link.sent.back().text));
  SessionOutput out;
  link.session->stop(link.now, out);
  REQUIRE(out.at_count == 1);
  const std::string text(out.at[0].view());
  CHECK_FALSE(sends_motion(text));
  AtDatagramReader reader(text);
  AtCommand command;
  AtCommandType last = AtCommandType::kOther;
  for (AtParseStatus st; (st = reader.next(command)) != AtParseStatus::kEnd;) {
    REQUIRE(st == AtParseStatus::kOk);
    last = command.type;
  }
  CHECK(last == AtCommandType::kPcmd);
  CHECK(contains(text, "AT*REF="));
  CHECK(contains(text, ",290718208\r"));  // still flying: the take-off bit as sent
  CHECK(link.status().link == LinkState::kIdle);
}
