// Forged mocap reports from the mocap server's own address (issue 25):
// quadtrack-sim serve, as a separate process, sends every VRPN UDP link a
// second stream of reports displaced by 0.3 m from 127.0.0.1 (its own
// address) on another port, numbered as the true stream's next or far
// ahead of it. The daemon must refuse and count them while the true vehicle
// (serve's --truth CSV) holds its point. Before the lock to the first valid
// report's address and port, the forgery won every seqno race and moved
// the vehicle by the offset.
#include <signal.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "daemon_fixture.hpp"

using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

struct Deviation {
  int rows = 0;
  double max_m = 0;  // largest 3-D distance from the hold point
};

// Rows of serve's truth CSV with since_takeoff_s in [from_s, to_s].
Deviation deviation_from(const std::string& path, double from_s, double to_s, double x, double y,
                         double z) {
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
                 dz = std::stod(cells[5]) - z;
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
