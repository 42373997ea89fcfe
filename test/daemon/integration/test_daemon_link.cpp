// The drone link after a Wi-Fi drop, as a lab sees it (issue 24): quadtrackd
// against quadtrack-sim serve with a 2.3 s navdata blackout in flight
// (longer than drone.link_lost_ms, shorter than navdata_stale + grace). On
// a99bbbc the link stayed `configuring`, status said flying, every PCMD was a
// hover, and the next take-off timed out.
#include <signal.h>

#include <asio/io_context.hpp>
#include <asio/ip/udp.hpp>
#include <catch2/catch.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.hpp"

using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

const std::string kCtl = QUADTRACK_BINARY_DIR "/quadtrackctl";

nlohmann::json status_of(const std::string& sock) {
  const auto r = run_process(kCtl, {"--socket", sock, "status", "--json"}, 10s);
  const auto j = nlohmann::json::parse(r.out, nullptr, false);
  return j.is_object() ? j : nlohmann::json::object();
}

}  // namespace

TEST_CASE("quadtrackd: a 2.3 s navdata blackout in flight - the link is ready again and flies") {
  World w({"sim.faults.navdata_blackout.at_s=9", "sim.faults.navdata_blackout.duration_s=2.3"});
  Process daemon(kDaemon, w.daemon_args({"mission.type=hover",
                                         "mission.hover.position=[0, 0, 1.0]"}));
  const std::string sock = w.dir + "/ctl.sock";
  const auto ctl = [&](std::vector<std::string> a) {
    a.insert(a.begin(), {"--socket", sock});
    return run_process(kCtl, a, 10s);
  };
  REQUIRE(saw(daemon, "init -> landed", 30s));
  REQUIRE(ctl({"takeoff"}).status.success());
  REQUIRE(saw(daemon, "taking_off -> flying", 20s));
  REQUIRE(saw(daemon, "flying -> failsafe: navdata_lost", 15s));
  // While it lasts the replies and status say so: not flying, not accepted.
  const auto hold = ctl({"hold"});
  INFO(hold.out << hold.err);
  CHECK(hold.status.code == 1);
  CHECK(hold.err.find("hold refused: navdata_lost") != std::string::npos);
  const auto during = status_of(sock);
  INFO(during.dump());
  CHECK(during.value("state", "") == "failsafe");
  // (the session's "link configuring -> ready" comes just before this line)
  REQUIRE(saw(daemon, "failsafe -> flying: recovered", 10s));

  // Back under control: ready, flying, and the loop's ticks send AT datagrams again.
  const auto a = status_of(sock);
  std::this_thread::sleep_for(1s);
  const auto b = status_of(sock);
  INFO(a.dump() << "\n" << b.dump());
  CHECK(b.value("state", "") == "flying");
  CHECK(b.value("drone_link", "") == "ready");
  CHECK(b.value("drone_reconnects", 0) >= 1);
  CHECK(b.value("commands_sent", 0) - a.value("commands_sent", 0) > 20);
  CHECK(b["battery_pct"].is_number());
  CHECK(b["navdata_age_ms"].is_number());
  CHECK(ctl({"hold"}).status.success());

  // Land, and a new take-off works.
  CHECK(ctl({"land"}).status.success());
  REQUIRE(saw(daemon, "landing -> landed", 20s));
  const auto again = ctl({"takeoff"});
  INFO(again.out << again.err);
  CHECK(again.out.find("takeoff: accepted") != std::string::npos);
  CHECK(saw(daemon, "taking_off -> flying", 20s));
  daemon.signal(SIGTERM);
  const auto exit = daemon.wait(30s);
  REQUIRE(exit.has_value());
  CHECK(exit->success());
}

TEST_CASE("quadtrackd: status before any pose or navdata - unknown is null - nothing sent") {
  // The mocap server is up but has no tracker of that name, and the drone's
  // ports lead to a socket of ours that never answers: the daemon knows
  // nothing yet, and says so.
  World w;
  asio::io_context io;
  asio::ip::udp::socket silent(
      io, asio::ip::udp::endpoint(asio::ip::make_address_v4("127.0.0.1"), 0));
  const std::string port = std::to_string(silent.local_endpoint().port());
  Process daemon(kDaemon,
                 w.daemon_args({"mission.type=hover", "mission.hover.position=[0, 0, 1.0]",
                                "drone.at_port=" + port, "drone.navdata_port=" + port,
                                "mocap.tracker=nosuch@127.0.0.1:" +
                                    std::to_string(w.serve.vrpn_port)}));
  const std::string sock = w.dir + "/ctl.sock";
  REQUIRE(saw(daemon, "running", 30s));
  std::this_thread::sleep_for(1500ms);
  const auto s = status_of(sock);
  INFO(s.dump());
  CHECK(s.value("state", "") == "init");
  CHECK(s["battery_pct"].is_null());
  CHECK(s["navdata_age_ms"].is_null());
  CHECK(s["pose_age_ms"].is_null());
  CHECK(s["d_m"].is_null());
  CHECK(s.value("commands_sent", 1) == 0);
  CHECK(s.value("at_datagrams", 1) == 0);  // no AT command before navdata is read
  CHECK(s.value("mocap_link", "") == "linked, no reports for nosuch");
  const auto text = run_process(kCtl, {"--socket", sock, "status"}, 10s);
  INFO(text.out);
  CHECK(text.out.find("battery:         unknown") != std::string::npos);
  CHECK(text.out.find("pose age:        unknown    navdata age: unknown") != std::string::npos);
  CHECK(text.out.find("distance:        unknown") != std::string::npos);
  const auto takeoff = run_process(kCtl, {"--socket", sock, "takeoff"}, 10s);
  CHECK(takeoff.status.code == 1);
  CHECK(takeoff.err.find("takeoff refused: navdata_lost") != std::string::npos);
  const auto land = run_process(kCtl, {"--socket", sock, "land"}, 10s);
  INFO(land.out << land.err);
  CHECK(land.status.success());
  CHECK(land.out.find("land: accepted: pending link (navdata_lost)") != std::string::npos);
  daemon.signal(SIGTERM);
  REQUIRE(daemon.wait(30s).has_value());
}
