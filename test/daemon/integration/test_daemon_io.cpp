// What quadtrackd shows an operator beyond the control socket, each against
// `quadtrack-sim serve` as a separate process: the --record pcap.
#include <signal.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.hpp"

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
