// What quadtrackd shows an operator beyond the control socket, each against
// `quadtrack-sim serve` as a separate process: the --record pcap, systemd's
// notifications and journald priorities, live telemetry, the warnings that
// say what to do.
#include <signal.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.hpp"
#include "support/datagram_listener.hpp"

using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

// An autostart hover at 1 m (a hover mission does not end by itself).
const std::vector<std::string> kHover = {"daemon.autostart=true", "mission.type=hover",
                                         "mission.hover.position=[0, 0, 1.0]"};

// Flies the hover for `flying`, then SIGTERM: the daemon lands and exits 0.
void fly_then_stop(Process& daemon, std::chrono::milliseconds flying) {
  REQUIRE(saw(daemon, "-> flying", 30s));
  std::this_thread::sleep_for(flying);
  daemon.signal(SIGTERM);
}

}  // namespace

TEST_CASE(
    "quadtrackd: --record writes a pcap that quadtrack-inspect decodes - every AT and "
    "mocap datagram counted") {
  World w;
  const std::string pcap = w.dir + "/flight.pcap";
  auto args = w.daemon_args(kHover);
  args.insert(args.end(), {"--record", pcap});
  Process daemon(kDaemon, args);
  fly_then_stop(daemon, 2s);
  const auto status = daemon.wait(30s);
  const std::string err = daemon.stderr_text();
  INFO(err);
  REQUIRE(status.has_value());
  REQUIRE(status->success());
  const auto line = err.find("datagrams: at_datagrams=");
  REQUIRE(line != std::string::npos);
  const std::string counts = err.substr(line, err.find('\n', line) - line);
  const double at_datagrams = number_after(counts, "at_datagrams=");
  const double mocap_datagrams = number_after(counts, "mocap_datagrams=");
  CHECK(number_after(counts, "send_errors=") == 0);
  CHECK(number_after(counts, "pcap_dropped=") == 0);
  CHECK(at_datagrams > 100);     // ~6 s of REF + PCMD: the keep-alive and one per pose in flight
  CHECK(mocap_datagrams > 300);  // 100 Hz poses

  const auto inspect = run_process(kInspect,
                                   {"--json", "--at-port", std::to_string(w.serve.at_port),
                                    "--navdata-port", std::to_string(w.serve.navdata_port),
                                    "--vrpn-port", std::to_string(w.serve.vrpn_port), pcap},
                                   60s);
  INFO(inspect.err);
  REQUIRE(inspect.status.success());
  // Frames, not lines: an AT datagram carries several commands.
  std::set<long> at_frames, mocap_frames;
  long navdata = 0, bad = 0;
  std::stringstream lines(inspect.out);
  for (std::string text; std::getline(lines, text);) {
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded() || !j.is_object()) {
      ++bad;
      continue;
    }
    const std::string protocol = j.value("protocol", "");
    if (protocol == "at" && !j.contains("error")) at_frames.insert(j.value("frame", -1L));
    if (protocol == "navdata" && j.value("checksum_ok", false)) ++navdata;
    if (j.value("channel", "") == "udp" && j.value("tracker", "") == "drone1")
      mocap_frames.insert(j.value("frame", -1L));
  }
  CHECK(bad == 0);
  CHECK(navdata > 20);  // 15 Hz demo navdata
  CHECK(static_cast<double>(at_frames.size()) == at_datagrams);
  CHECK(static_cast<double>(mocap_frames.size()) == mocap_datagrams);
}

TEST_CASE("quadtrackd: --record to a path that cannot be written exits 73 naming it") {
  World w;
  const std::string path = w.dir + "/no-such-dir/flight.pcap";
  auto args = w.daemon_args({});
  args.insert(args.end(), {"--record", path});
  const auto r = run_process(kDaemon, args, 20s);
  INFO(r.err);
  CHECK(r.status.exited);
  CHECK(r.status.code == 73);
  CHECK(r.err.find(path) != std::string::npos);
}

TEST_CASE(
    "quadtrackd under systemd: READY - STATUS - WATCHDOG while ticking - STOPPING - journald "
    "priorities") {
  World w;
  const std::string notify = w.dir + "/notify";
  DatagramListener listener(notify);
  REQUIRE(listener.bound());
  // WatchdogSec=0.4s: a WATCHDOG=1 every 0.2 s while the control loop ticks.
  Process daemon(kDaemon, w.daemon_args({}),
                 {"NOTIFY_SOCKET=" + notify, "WATCHDOG_USEC=400000", "WATCHDOG_PID",
                  "JOURNAL_STREAM=8:12345"});
  std::vector<std::string> messages;
  const auto until = [&](const std::function<bool(const std::string&)>& match,
                         std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      const auto m = listener.next(200ms);
      if (!m) continue;
      messages.push_back(*m);
      if (match(*m)) return true;
    }
    return false;
  };
  const auto all = [&] {
    std::string text;
    for (const auto& m : messages) text += m + " | ";
    return text;
  };
  CHECK(until([](const std::string& m) { return m == "READY=1"; }, 20s));
  // The summary names the state, d, the battery and the latency p99.
  CHECK(until([](const std::string& m) { return m.rfind("STATUS=landed", 0) == 0; }, 20s));
  INFO(all());
  const std::string status = *std::find_if(messages.rbegin(), messages.rend(), [](const auto& m) {
    return m.rfind("STATUS=landed", 0) == 0;
  });
  CHECK(status.find(" d=") != std::string::npos);
  CHECK(status.find("battery=") != std::string::npos);
  CHECK(status.find("latency p99=") != std::string::npos);
  int watchdogs = 0;
  CHECK(until([&](const std::string& m) { return m == "WATCHDOG=1" && ++watchdogs == 5; }, 10s));
  daemon.signal(SIGTERM);
  CHECK(until([](const std::string& m) { return m == "STOPPING=1"; }, 10s));
  const auto exit = daemon.wait(10s);
  REQUIRE(exit.has_value());
  CHECK(exit->success());
  // Every line of the log carries an sd-daemon priority, and no timestamp.
  const std::string err = daemon.stderr_text();
  INFO(err);
  std::stringstream lines(err);
  int info_lines = 0, bad = 0;
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("<6>", 0) == 0) ++info_lines;
    if (!std::regex_search(line, std::regex("^<[0-7]>[^0-9]"))) ++bad;
  }
  CHECK(info_lines >= 3);
  CHECK(bad == 0);
  CHECK(err.find("<6>supervisor: init -> landed") != std::string::npos);
}

using UdpListener = DatagramListener;  // on 127.0.0.1, an ephemeral port

TEST_CASE("quadtrackd: telemetry - PlotJuggler JSON over UDP with timestamp - state - d_m") {
  World w;
  UdpListener plotjuggler;
  REQUIRE(plotjuggler.port() != 0);
  auto sets = kHover;
  sets.insert(sets.end(),
              {"telemetry.enabled=true", "telemetry.address=127.0.0.1",
               "telemetry.port=" + std::to_string(plotjuggler.port()), "telemetry.rate_hz=20"});
  Process daemon(kDaemon, w.daemon_args(sets));
  REQUIRE(saw(daemon, "-> flying", 30s));
  // The ones queued since start-up (the take-off and its frame probe) first: the
  // check below is on datagrams as they come.
  while (plotjuggler.next(std::chrono::milliseconds(1))) {
  }
  // Datagrams while flying: each one JSON object; the state and d as flown.
  int datagrams = 0, flying = 0;
  double last_timestamp = 0;
  const auto end = std::chrono::steady_clock::now() + 2s;
  while (std::chrono::steady_clock::now() < end) {
    const auto d = plotjuggler.next(1s);
    if (!d) continue;
    ++datagrams;
    const auto j = nlohmann::json::parse(*d, nullptr, false);
    INFO(*d);
    REQUIRE_FALSE(j.is_discarded());
    REQUIRE(j.contains("timestamp"));
    REQUIRE(j["timestamp"].is_number());
    const double wall_s =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    CHECK(std::abs(j["timestamp"].get<double>() - wall_s) < 5.0);  // seconds since the epoch
    CHECK(j["timestamp"].get<double>() >= last_timestamp);
    last_timestamp = j["timestamp"].get<double>();
    const auto& q = j["quadtrackd"];
    REQUIRE(q.contains("state"));
    REQUIRE(q.contains("d_m"));
    CHECK(q["d_m"].is_number());
    if (q["state"] == "flying") {
      ++flying;
      CHECK(q["d_m"].get<double>() < 0.5);  // hovering at the target
    }
  }
  INFO(daemon.stderr_text());
  CHECK(datagrams >= 20);  // 20 Hz for 2 s, less what a loaded machine delays
  CHECK(flying >= 10);
  daemon.signal(SIGTERM);
  const auto exit = daemon.wait(30s);
  REQUIRE(exit.has_value());
  CHECK(exit->success());
}

TEST_CASE("quadtrackd: telemetry is off by default") {
  World w;
  UdpListener plotjuggler;
  REQUIRE(plotjuggler.port() != 0);
  // The configured port is ours, but telemetry.enabled stays false.
  Process daemon(kDaemon, w.daemon_args({"telemetry.port=" + std::to_string(plotjuggler.port())}));
  REQUIRE(saw(daemon, "init -> landed", 30s));
  CHECK_FALSE(plotjuggler.next(1500ms).has_value());
  daemon.signal(SIGTERM);
  CHECK(daemon.wait(10s).has_value());
}

namespace {
// Lines of `text` containing `needle`.
int count_lines(const std::string& text, const std::string& needle) {
  int n = 0;
  std::stringstream lines(text);
  for (std::string line; std::getline(lines, line);)
    if (line.find(needle) != std::string::npos) ++n;
  return n;
}
}  // namespace

TEST_CASE("quadtrackd: linked to VRPN - no report for the tracker - warns naming what was seen") {
  World w;
  auto args = w.daemon_args({});
  args.insert(args.end(),
              {"--set", "mocap.tracker=drone2@127.0.0.1:" + std::to_string(w.serve.vrpn_port)});
  Process daemon(kDaemon, args);
  const auto warning = daemon.wait_for_line(
      [](const std::string& l) { return l.find("[warning] mocap:") != std::string::npos; }, 20s,
      true);
  REQUIRE(warning.has_value());
  INFO(*warning);
  CHECK(warning->find("no report for tracker 'drone2' sensor 0") != std::string::npos);
  CHECK(warning->find("the server reports 'drone1' sensor 0") != std::string::npos);
  CHECK(warning->find("set mocap.tracker") != std::string::npos);
  std::this_thread::sleep_for(3s);
  daemon.signal(SIGTERM);
  REQUIRE(daemon.wait(10s).has_value());
  // Rate-limited: one every 10 s, not one per check.
  CHECK(count_lines(daemon.stderr_text(), "no report for tracker") == 1);
}

TEST_CASE("quadtrackd: mocap server unreachable - warns after N attempts - rate-limited") {
  // A port nobody listens on: bound, read and closed again.
  unsigned closed_port = 0;
  {
    UdpListener probe;
    closed_port = probe.port();
  }
  REQUIRE(closed_port != 0);
  const std::string dir = unique_dir();
  std::vector<std::string> args = {"--config", kSimConfig};
  const std::vector<std::string> sets = {
      "daemon.socket=" + dir + "/ctl.sock",
      "drone.at_port=9",
      "drone.navdata_port=9",
      "mocap.tracker=drone1@127.0.0.1:" + std::to_string(closed_port),
      "mocap.request_interval_ms=100",
      "daemon.warn_mocap_attempts=3"};
  for (const auto& s : sets) args.insert(args.end(), {"--set", s});
  Process daemon(kDaemon, args);
  const auto warning = daemon.wait_for_line(
      [](const std::string& l) { return l.find("still unreachable") != std::string::npos; }, 20s,
      true);
  REQUIRE(warning.has_value());
  INFO(*warning);
  CHECK(warning->find("[warning]") != std::string::npos);
  // The service thread samples the attempt count every 100 ms while attempts
  // also come every 100 ms: on a loaded machine it may first see the 4th. The
  // line names the count it saw, which is at least the configured 3.
  const std::string unreachable =
      "127.0.0.1:" + std::to_string(closed_port) + " still unreachable after ";
  REQUIRE(warning->find(unreachable) != std::string::npos);
  const double attempts = number_after(*warning, unreachable);
  CHECK(attempts >= 3);
  CHECK(attempts <= 5);
  CHECK(warning->find("is the server running") != std::string::npos);
  std::this_thread::sleep_for(3s);  // 30 more attempts: still one warning
  daemon.signal(SIGTERM);
  REQUIRE(daemon.wait(10s).has_value());
  CHECK(count_lines(daemon.stderr_text(), "still unreachable") == 1);
}
