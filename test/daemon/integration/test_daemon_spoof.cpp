// Forged mocap reports from the mocap server's own address (issue 25):
// quadtrack-sim serve, as a separate process, sends every VRPN UDP link a
// second stream of reports displaced by 0.3 m from 127.0.0.1 (its own
// address) on another port, numbered as the true stream's next or far
// ahead of it. The daemon must refuse and count them while the true vehicle
// (serve's --truth CSV) holds its point. Before the lock to the first valid
// report's address and port, the forgery won every seqno race and moved
// the vehicle by the offset. A forger with the server's own address *and*
// port passes that lock: the frame monitor (navdata vs mocap velocity) is
// what catches it, the second test.
#include <signal.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon_fixture.hpp"

using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

const std::string kCtl = QUADTRACK_BINARY_DIR "/quadtrackctl";

struct Deviation {
  int rows = 0;
  double max_m = 0;  // largest distance from the hold point
};

// The largest distance of serve's true vehicle (its --truth CSV) from (x, y, z)
// over the rows with since_takeoff_s in [from_s, to_s]; `horizontal`: in x and y
// only (for a window with a landing in it).
Deviation deviation_from(const std::string& path, double from_s, double to_s, double x, double y,
                         double z, bool horizontal = false) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // t_s,since_takeoff_s,mode,x,y,z,...
  Deviation d;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (cells.size() < 6) continue;
    const double t = std::stod(cells[1]);
    if (t < from_s || t > to_s) continue;
    const double dx = std::stod(cells[3]) - x, dy = std::stod(cells[4]) - y,
                 dz = horizontal ? 0.0 : std::stod(cells[5]) - z;
    d.max_m = std::max(d.max_m, std::sqrt(dx * dx + dy * dy + dz * dz));
    ++d.rows;
  }
  return d;
}

}  // namespace

TEST_CASE("quadtrackd: poses forged from the mocap server's address on another port are refused") {
  for (const int ahead : {0, 100000}) {
    INFO("forged seqno: the true stream's next + " << ahead);
    World w({"sim.faults.spoof.at_s=8.5", "sim.faults.spoof.duration_s=8",
             "sim.faults.spoof.address=127.0.0.1", "sim.faults.spoof.offset_m=[0.3, 0, 0]",
             "sim.faults.spoof.seqno_ahead=" + std::to_string(ahead)},
            90, "truth.csv");
    Process daemon(kDaemon, w.daemon_args({"daemon.autostart=true", "mission.type=hover",
                                           "mission.hover.position=[0, 0, 1.0]"}));
    REQUIRE(saw(w.serve.process, "spoofed navdata and mocap from 127.0.0.1 start", 60s));
    // While it lasts, status shows the refusals (not only the exit line).
    std::this_thread::sleep_for(2s);
    const auto r = run_process(kCtl, {"--socket", w.dir + "/ctl.sock", "status", "--json"}, 10s);
    const auto during = nlohmann::json::parse(r.out, nullptr, false);
    INFO(r.out << r.err);
    REQUIRE(during.is_object());
    CHECK(during.value("state", "") == "flying");
    CHECK(during.value("mocap_udp_foreign", 0) > 100);  // 2 s of 100 Hz forgeries
    CHECK(during.value("mocap_udp_lost", 0) < 1000);
    REQUIRE(saw(w.serve.process, "spoofed navdata and mocap from 127.0.0.1 end", 30s));
    REQUIRE(daemon.signal(SIGTERM));  // lands, then exits
    const auto status = daemon.wait(40s);
    const std::string err = daemon.stderr_text();
    INFO(err);
    REQUIRE(status.has_value());
    CHECK(status->success());
    CHECK(err.find("landing -> landed") != std::string::npos);
    CHECK(err.find("failsafe") == std::string::npos);
    REQUIRE(w.serve.process.signal(SIGTERM));
    REQUIRE(w.serve.process.wait(10s).has_value());
    const std::string serve_out = w.serve.process.stdout_text();
    INFO(serve_out);
    // The attack ran: serve sent its forgeries...
    const double spoofed = number_after(serve_out, "\"spoofed_datagrams\":");
    CHECK(spoofed > 400);  // 8 s of 100 Hz reports
    // ...and the daemon refused them unread, counted as foreign (the last log line).
    CHECK(err.find("mocap: UDP datagram from 127.0.0.1:") != std::string::npos);
    const auto links = err.rfind("links: ");
    REQUIRE(links != std::string::npos);
    const double foreign = number_after(err.substr(links), "udp_foreign=");
    CHECK(foreign >= 0.95 * spoofed);
    CHECK(foreign <= spoofed);
    // The loss counter stays sane whatever the forged numbering.
    CHECK(number_after(err.substr(links), "udp_lost=") < 1000);
    // The true vehicle held its point while the forgeries came (from 0.5 s in; they
    // start after the take-off's frame probe, whose open-loop legs move it ~0.13 m).
    const Deviation d = deviation_from(w.dir + "/truth.csv", 9.0, 16.5, 0, 0, 1.0);
    WARN("spoof (seqno +" << ahead << "): " << spoofed << " forged datagrams, " << foreign
                          << " refused as foreign; true vehicle within " << d.max_m
                          << " m of the hold point over " << d.rows << " rows");
    CHECK(d.rows > 400);
    CHECK(d.max_m < 0.1);
  }
}

namespace {

struct SamePortRun {
  std::string err;
  Deviation during;  // the true vehicle from the spoof's start to its end
  double spoofed = -1;
};

// Forgeries from the server's own socket (its address and port), each sent
// ahead of the cycle's true datagram so that it wins the seqno race, their
// offset growing to 1 m in x over 4 s (0.25 m/s): no transport check can tell
// them, so they steer the drone unless the frame monitor sees navdata's
// velocity disagree with the mocap's (issue 25's defence in depth, issue 20).
SamePortRun fly_same_port_spoof(const std::vector<std::string>& daemon_sets) {
  World w({"sim.faults.spoof.at_s=9", "sim.faults.spoof.duration_s=8",
           "sim.faults.spoof.same_port=true", "sim.faults.spoof.ramp_s=4",
           "sim.faults.spoof.offset_m=[1, 0, 0]", "sim.faults.spoof.address=127.0.0.1"},
          90, "truth.csv");
  std::vector<std::string> sets = {"daemon.autostart=true", "mission.type=hover",
                                   "mission.hover.position=[0, 0, 1.0]"};
  sets.insert(sets.end(), daemon_sets.begin(), daemon_sets.end());
  Process daemon(kDaemon, w.daemon_args(sets));
  SamePortRun run;
  REQUIRE(saw(w.serve.process, "spoofed navdata and mocap from 127.0.0.1 start", 60s));
  REQUIRE(saw(w.serve.process, "spoofed navdata and mocap from 127.0.0.1 end", 30s));
  daemon.signal(SIGTERM);  // lands if it is still up, then exits
  const auto status = daemon.wait(40s);
  run.err = daemon.stderr_text();
  INFO(run.err);
  REQUIRE(status.has_value());
  CHECK(status->success());
  REQUIRE(w.serve.process.signal(SIGTERM));
  REQUIRE(w.serve.process.wait(10s).has_value());
  run.spoofed = number_after(w.serve.process.stdout_text(), "\"spoofed_datagrams\":");
  run.during = deviation_from(w.dir + "/truth.csv", 9.0, 17.0, 0, 0, 1.0, true);
  return run;
}

}  // namespace

TEST_CASE("quadtrackd: poses forged from the server's own socket steer slowly - the frame "
          "monitor lands") {
  const SamePortRun run = fly_same_port_spoof({});
  INFO(run.err);
  CHECK(run.spoofed > 400);
  // Caught by the in-flight monitor, not by a transport check: hover, then land.
  const auto caught = run.err.find("flying -> failsafe: frame_mismatch");
  CHECK(caught != std::string::npos);
  CHECK(run.err.find("failsafe -> landing: frame_mismatch") != std::string::npos);
  CHECK(run.err.find("landing -> landed") != std::string::npos);
  WARN("same-port spoof ramping 0.25 m/s, monitor on: " << run.spoofed
                                                         << " forged datagrams; the true vehicle "
                                                         << "within " << run.during.max_m
                                                         << " m of its hold point in x-y");
  CHECK(run.during.rows > 400);
  // Without the monitor the same attack moves it 1 m (the [by-hand] case below).
  CHECK(run.during.max_m < 0.3);
}

// The attack without the defence, for the figure: run by hand with
//   build/test/quadtrack-test-daemon-integration "[by-hand]"
TEST_CASE("quadtrackd: same-port spoof with the frame monitor off steers the drone", "[.][by-hand]") {
  const SamePortRun run = fly_same_port_spoof({"supervisor.frame_check.monitor=false"});
  WARN("same-port spoof ramping 0.25 m/s, monitor off: " << run.spoofed
                                                          << " forged datagrams; the true vehicle "
                                                          << "up to " << run.during.max_m
                                                          << " m from its hold point in x-y");
  CHECK(run.err.find("frame_mismatch") == std::string::npos);
  CHECK(run.during.max_m > 0.5);
}
