// The session's guards, through its sockets: no motion during take-off, the
// take-off bit cleared after an emergency the drone entered by itself, an
// emergency request across a reconnect, take-off refused when the drone is not
// landed, navdata from a sender that is not the drone, and the emergency-timeout
// and link-lost errors. Seeded faults of tools/mutants.txt (session-*) are
// killed here (issue 11 found them surviving the rest of the suite).
#include <asio/io_context.hpp>
#include <asio/ip/udp.hpp>
#include <catch2/catch.hpp>
#include <chrono>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "quadtrack/ardrone/at_command.hpp"
#include "quadtrack/ardrone/navdata_encoder.hpp"
#include "quadtrack/ardrone/navdata_state.hpp"
#include "quadtrack/ardrone/session/io/session.hpp"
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

void connect(VirtualLink& link) {
  REQUIRE(link.run_until([&] { return link.ready(); }, 5000ms));
  REQUIRE(link.status().configured);
}

void take_off(VirtualLink& link) {
  connect(link);
  link.request(FlightRequest::kTakeoff);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 10000ms));
  REQUIRE(link.truth().mode == VehicleMode::kHovering);
}

// The comma-separated fields after "AT*<name>=" in every command of `text`.
std::vector<std::vector<std::string>> commands(std::string_view text, std::string_view name) {
  std::vector<std::vector<std::string>> out;
  const std::string prefix = "AT*" + std::string(name) + "=";
  for (std::size_t at = text.find(prefix); at != std::string_view::npos;
       at = text.find(prefix, at + 1)) {
    std::vector<std::string> fields;
    std::size_t i = at + prefix.size();
    std::string field;
    for (; i < text.size() && text[i] != '\r'; ++i) {
      if (text[i] == ',') {
        fields.push_back(field);
        field.clear();
      } else {
        field += text[i];
      }
    }
    fields.push_back(field);
    out.push_back(fields);
  }
  return out;
}

// Replaces the drone's navdata for `duration` with packets written here: the
// last state word with `set_bits` added and `clear_bits` removed, and `major`
// as the control state, one every 5 ms. The drone still hears the AT commands.
void feed_forged(VirtualLink& link, std::uint32_t set_bits, std::uint32_t clear_bits,
                 CtrlState major, std::chrono::milliseconds duration) {
  link.navdata_up = false;
  NavdataWriter writer;
  std::uint32_t sequence = link.status().navdata.sequence;
  const std::uint32_t state = (link.status().navdata.state | set_bits) & ~clear_bits;
  NavdataDemo demo = link.status().navdata.demo;
  demo.ctrl_state = make_ctrl_state(major);
  const auto end = link.now + duration;
  while (link.now < end) {
    for (int i = 0; i < 5; ++i) link.step();
    link.session->on_navdata(writer.demo_packet(state, ++sequence, demo), link.now);
  }
}

}  // namespace

TEST_CASE("no movement PCMD is sent while a take-off is in progress") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  connect(link);
  model::Control u = model::Control::Zero();
  u(0) = 0.5;
  link.set_command(u);  // the caller asks for motion all along
  const std::size_t first = link.sent.size();
  link.request(FlightRequest::kTakeoff);
  REQUIRE(
      link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 10000ms));
  // Every tick before the one that saw the drone hovering (that tick ends the
  // take-off and may move).
  const auto done_at = link.sent.back().time;
  int pcmds = 0;
  for (std::size_t i = first; i < link.sent.size() && link.sent[i].time < done_at; ++i) {
    for (const auto& fields : commands(link.sent[i].text, "PCMD")) {
      ++pcmds;
      REQUIRE(fields.size() == 6);
      INFO(link.sent[i].text);
      CHECK(fields[1] == "0");  // flag 0: hover
    }
  }
  CHECK(pcmds > 20);  // the take-off took more than 20 ticks
  // Once hovering, the same command moves it (the check above can fail).
  link.run_for(300ms);
  CHECK(link.status().pcmd_hover == false);
}

TEST_CASE("a drone entering emergency by itself gets the take-off bit cleared") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  REQUIRE(link.status().ref_takeoff);
  feed_forged(link, state_bits::kEmergency, state_bits::kFlying, CtrlState::kDefault, 300ms);
  CHECK(link.status().error == SessionError::kUnexpectedEmergency);
  CHECK_FALSE(link.status().ref_takeoff);
  const auto refs = commands(link.sent.back().text, "REF");
  REQUIRE(refs.size() == 1);
  CHECK((std::stoul(refs[0][1]) & ref_bits::kTakeoff) == 0);
}

TEST_CASE("an emergency request in progress survives a reconnect and is applied after it") {
  SessionSettings s = session_settings();
  s.link_degraded_ms = 200;
  s.link_lost_ms = 500;            // the link is lost before ...
  s.emergency_timeout_ms = 10000;  // ... the emergency times out
  VirtualLink link(s, FakeDroneSettings{});
  take_off(link);
  link.link_up = false;
  link.request(FlightRequest::kEmergency);
  link.run_for(800ms);
  REQUIRE(link.status().counters.reconnects == 1);
  link.link_up = true;
  CHECK(link.run_until([&] { return link.truth().mode == VehicleMode::kEmergency; }, 8000ms));
  CHECK(link.run_until([&] { return link.status().request_state == RequestState::kDone; }, 8000ms));
}

TEST_CASE("take-off is refused when the drone is neither landed nor airborne") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  connect(link);
  // Landing (not landed, not airborne) as the drone reports it.
  feed_forged(link, 0, state_bits::kFlying, CtrlState::kLanding, 100ms);
  link.request(FlightRequest::kTakeoff);
  feed_forged(link, 0, state_bits::kFlying, CtrlState::kLanding, 300ms);
  CHECK(link.status().request_state == RequestState::kFailed);
  CHECK(link.status().error == SessionError::kTakeoffRefused);
  CHECK_FALSE(link.status().ref_takeoff);
}

TEST_CASE("an emergency the drone never shows is reported as an emergency timeout") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  // The drone never hears a REF with the emergency bit.
  link.at_filter = [](std::string_view datagram) {
    for (const auto& fields : commands(datagram, "REF"))
      if ((std::stoul(fields[1]) & ref_bits::kEmergency) != 0) return false;
    return true;
  };
  link.request(FlightRequest::kEmergency);
  REQUIRE(link.run_until(
      [&] {
        return link.status().request_state != RequestState::kInProgress &&
               link.status().request_state != RequestState::kPending;
      },
      5000ms));
  CHECK(link.status().request_state == RequestState::kFailed);
  CHECK(link.status().error == SessionError::kEmergencyTimeout);
  CHECK(link.truth().mode == VehicleMode::kHovering);
}

TEST_CASE("navdata silence longer than link_lost_ms is reported as link lost") {
  VirtualLink link(session_settings(), FakeDroneSettings{});
  take_off(link);
  link.navdata_up = false;
  link.run_for(std::chrono::milliseconds(session_settings().link_lost_ms + 100));
  CHECK(link.status().counters.reconnects == 1);
  CHECK(link.status().error == SessionError::kLinkLost);
}

TEST_CASE("navdata from a sender that is not the drone is counted and never decoded") {
  asio::io_context io;
  using asio::ip::udp;
  const udp::endpoint loopback(asio::ip::make_address_v4("127.0.0.1"), 0);
  udp::socket drone(io, loopback);  // stands in for the drone: silent until told
  udp::socket stranger(io, loopback);
  SessionSettings s = session_settings();
  s.local_address = "127.0.0.1";
  s.at_port = drone.local_endpoint().port();
  s.navdata_port = drone.local_endpoint().port();
  Session session(io, s);
  session.start();
  std::thread runner([&] { io.run(); });
  const udp::endpoint session_navdata(loopback.address(), session.local_navdata_port());

  NavdataWriter writer;
  NavdataDemo demo;
  demo.ctrl_state = make_ctrl_state(CtrlState::kLanded);
  const auto packet =
      writer.demo_packet(state_bits::kNavdataDemo | state_bits::kEmergency, 1000, demo);
  const auto wait_for = [&](auto&& done) {
    for (int i = 0; i < 200 && !done(); ++i) std::this_thread::sleep_for(10ms);
    return done();
  };
  stranger.send_to(asio::buffer(packet.data(), packet.size()), session_navdata);
  CHECK(wait_for([&] { return session.status().counters.navdata_foreign == 1; }));
  CHECK_FALSE(session.status().has_navdata);
  CHECK(session.status().counters.navdata.accepted == 0);
  // The same packet from the drone's address is decoded (the checks above can fail).
  drone.send_to(asio::buffer(packet.data(), packet.size()), session_navdata);
  CHECK(wait_for([&] { return session.status().has_navdata; }));
  CHECK(session.status().counters.navdata_foreign == 1);

  io.stop();
  runner.join();
  session.stop();
}
