// quadtrackd as an operator runs it: `quadtrack-sim serve` and `quadtrackd`
// as separate processes on ephemeral loopback ports. Every wait is bounded;
// the flights are short (a 0.5 m square, a few seconds of hover).
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.hpp"
#include "support/skip.hpp"

using namespace quadtrack;
using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

// The square of the autostart test: side 0.5 m at 0.25 m/s (8 s), at 1.3 m
// (above the 1 m take-off height, so the daemon holds at the start point first).
const std::vector<std::string> kSquare = {"mission.type=square", "mission.square.side_m=0.5",
                                          "mission.square.speed_mps=0.25",
                                          "mission.square.altitude_m=1.3"};

// The one file in `dir` ending in `suffix` ("" if none or several).
std::string only_file(const std::string& dir, const std::string& suffix) {
  std::string found;
  int count = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().string();
    if (name.size() >= suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      found = name;
      ++count;
    }
  }
  return count == 1 ? found : "";
}

struct MissionRms {
  int rows = 0;
  double rms_d = 0;
};

// Reads a flight-log CSV: RMS of column `d` over the rows whose `mode` is mission.
MissionRms mission_rms(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const auto columns = [](const std::string& text) {
    std::vector<std::string> out;
    std::stringstream ss(text);
    for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
    return out;
  };
  const auto header = columns(line);
  const auto index = [&](const char* name) {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const std::size_t mode = index("mode"), d = index("d");
  MissionRms r;
  double sum = 0;
  while (std::getline(in, line)) {
    const auto row = columns(line);
    if (row.size() != header.size() || row[mode] != "mission") continue;
    sum += std::stod(row[d]) * std::stod(row[d]);
    ++r.rows;
  }
  if (r.rows > 0) r.rms_d = std::sqrt(sum / r.rows);
  return r;
}

}  // namespace

TEST_CASE("quadtrackd: --version and --check-config of the sim preset") {
  const auto version = run_process(kDaemon, {"--version"}, 10s);
  CHECK(version.status.success());
  CHECK(version.out.rfind("quadtrackd ", 0) == 0);
  const auto ok = run_process(kDaemon, {"--config", kSimConfig, "--check-config"}, 10s);
  INFO(ok.err);
  CHECK(ok.status.success());
  const auto defaults = run_process(
      kDaemon, {"--config", QUADTRACK_SOURCE_DIR "/config/default.yaml", "--check-config"}, 10s);
  CHECK(defaults.status.success());
}

TEST_CASE("quadtrackd: a bad config exits 78 with one line naming the key") {
  const std::string dir = unique_dir();
  struct Bad {
    const char* what;
    std::vector<std::string> args;
    const char* named;
  };
  const std::vector<Bad> cases = {
      {"unknown key",
       {"--config", kSimConfig, "--set", "daemon.autostrat=true"},
       "daemon.autostrat"},
      {"unknown key in a named mission",
       {"--config", kSimConfig, "--set", "missions.small.type=square", "--set",
        "missions.small.square.sied_m=1"},
       "missions.small.square.sied_m"},
      {"wrong type",
       {"--config", kSimConfig, "--set", "daemon.autostart=maybe"},
       "daemon.autostart"},
      {"out of range",
       {"--config", kSimConfig, "--set", "failsafe.mocap_stale_ms=0"},
       "failsafe.mocap_stale_ms"},
      {"out of range (geofence)",
       {"--config", kSimConfig, "--set", "geofence.max_m=[1, 1, -1]"},
       "geofence.max_m"},
      {"missing file", {"--config", dir + "/missing.yaml"}, "missing.yaml"},
      {"unreadable file (a directory)", {"--config", dir}, dir.c_str()},
  };
  for (const auto& c : cases) {
    for (const bool check : {true, false}) {
      auto args = c.args;
      if (check) args.push_back("--check-config");
      INFO(c.what << (check ? " (--check-config)" : " (start)"));
      const auto r = run_process(kDaemon, args, 10s);
      INFO("stderr: " << r.err);
      CHECK(r.status.exited);
      CHECK(r.status.code == 78);
      CHECK(r.err.find(c.named) != std::string::npos);
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    }
  }
}

TEST_CASE("quadtrackd: an unreadable config file exits 78 with one line naming it") {
  // Mode 000 (the main file, and a file it extends). Root reads any file, so
  // as root the daemon runs as nobody (setpriv, util-linux).
  const std::string dir = unique_dir();
  REQUIRE(::chmod(dir.c_str(), 0755) == 0);
  const std::string unreadable = dir + "/unreadable.yaml";
  const std::string extending = dir + "/extends-unreadable.yaml";
  std::ofstream(unreadable) << "daemon:\n  autostart: false\n";
  std::ofstream(extending) << "extends: unreadable.yaml\n";
  REQUIRE(::chmod(unreadable.c_str(), 0) == 0);
  REQUIRE(::chmod(extending.c_str(), 0644) == 0);
  std::string program = kDaemon;
  std::vector<std::string> prefix;
  if (::geteuid() == 0) {
    if (::access("/usr/bin/setpriv", X_OK) != 0)
      skip_test("root reads a mode-000 file and /usr/bin/setpriv is missing");
    program = "/usr/bin/setpriv";
    prefix = {"--reuid=65534", "--regid=65534", "--clear-groups", kDaemon};
  }
  for (const std::string& config : {unreadable, extending}) {
    for (const bool check : {true, false}) {
      auto args = prefix;
      args.insert(args.end(), {"--config", config});
      if (check) args.push_back("--check-config");
      INFO(config << (check ? " (--check-config)" : " (start)"));
      const auto r = run_process(program, args, 10s);
      INFO("stderr: " << r.err);
      CHECK(r.status.exited);
      CHECK(r.status.code == 78);
      CHECK(r.err.find("cannot read file '" + unreadable + "'") != std::string::npos);
      CHECK(r.err.find("Permission denied") != std::string::npos);
      CHECK(std::count(r.err.begin(), r.err.end(), '\n') == 1);
    }
  }
}

TEST_CASE("quadtrackd: autostart flies the square with TPC - lands and exits 0") {
  World w;
  auto sets = kSquare;
  sets.insert(sets.end(), {"daemon.autostart=true", "daemon.exit_when_landed=true"});
  Process daemon(kDaemon, w.daemon_args(sets));
  const auto status = daemon.wait(90s);
  const std::string err = daemon.stderr_text();
  INFO(err);
  REQUIRE(status.has_value());
  CHECK(status->success());
  CHECK(err.find("-> taking_off: autostart") != std::string::npos);
  CHECK(err.find("mission_started") != std::string::npos);
  CHECK(err.find("flying -> landing: mission_complete") != std::string::npos);
  CHECK(err.find("landing -> landed: drone_landed") != std::string::npos);

  // The in-process flight of the same config and mission, from its start point.
  std::vector<std::string> run_args = {"run",
                                       "--config",
                                       kSimConfig,
                                       "--duration",
                                       "8",
                                       "--set",
                                       "sim.flight.initial_state=[0, 0, 1.3, 0, 0, 0]"};
  for (const auto& s : kSquare) run_args.insert(run_args.end(), {"--set", s});
  const auto in_process = run_process(kSim, run_args, 60s);
  REQUIRE(in_process.status.success());
  const double reference = number_after(in_process.out, "\"rms_d_m\":");
  // RMS d over the mission from the daemon's flight log (the rows in mode "mission").
  const std::string log = only_file(w.dir, ".csv");
  REQUIRE_FALSE(log.empty());
  const MissionRms from_log = mission_rms(log);
  const auto summary = err.find("mission summary:");
  REQUIRE(summary != std::string::npos);
  const double rms_logged = number_after(err.substr(summary), "rms_d_m=");
  const double rms_d = from_log.rms_d;
  INFO("flight log " << log << ": " << from_log.rows << " mission rows, RMS d " << rms_d
                     << " m (daemon's summary " << rms_logged << "), in-process " << reference
                     << " m");
  CHECK(from_log.rows >= 790);  // 8 s at 100 Hz
  CHECK(rms_logged == Approx(rms_d).margin(1e-3));
  // The daemon flies the same controller against the same plant model, but
  // through the link: PCMD refreshed every 30 ms by the session's stream,
  // 15 Hz navdata, the pose 0-10 ms old. 25 % (+ 2 cm) is the allowance.
  CHECK(rms_d > 0);
  CHECK(rms_d <= 1.25 * reference + 0.02);
}

TEST_CASE("quadtrackd: SIGTERM in flight lands before it exits 0") {
  World w;
  Process daemon(kDaemon, w.daemon_args({"daemon.autostart=true", "mission.type=hover",
                                         "mission.hover.position=[0, 0, 1.0]"}));
  REQUIRE(saw(daemon, "-> flying", 30s));
  std::this_thread::sleep_for(1s);
  daemon.signal(SIGTERM);
  const auto status = daemon.wait(30s);
  const std::string err = daemon.stderr_text();
  INFO(err);
  REQUIRE(status.has_value());
  CHECK(status->success());
  CHECK(err.find("SIGTERM: landing before exit") != std::string::npos);
  CHECK(err.find("-> landing: shutdown") != std::string::npos);
  CHECK(err.find("landing -> landed: drone_landed") != std::string::npos);
}

TEST_CASE("quadtrackd: SIGTERM on the ground exits at once") {
  World w;
  Process daemon(kDaemon, w.daemon_args({}));
  REQUIRE(saw(daemon, "init -> landed", 30s));
  daemon.signal(SIGTERM);
  const auto status = daemon.wait(5s);
  REQUIRE(status.has_value());
  CHECK(status->success());
}

namespace {
// An autostart hover at 1 m; the fault comes from the simulator (timed after the
// take-off's frame probe, about 5 s from the start); the daemon must hover, then
// land, then exit 0 (exit_when_landed).
std::string fly_into_fault(const std::vector<std::string>& serve_sets, const char* failsafe_line,
                           const char* landing_line) {
  World w(serve_sets);
  Process daemon(kDaemon, w.daemon_args({"daemon.autostart=true", "daemon.exit_when_landed=true",
                                         "mission.type=hover", "mission.duration_s=30",
                                         "mission.hover.position=[0, 0, 1.0]"}));
  const auto status = daemon.wait(60s);
  const std::string err = daemon.stderr_text();
  INFO(err);
  REQUIRE(status.has_value());
  CHECK(status->success());
  if (failsafe_line != nullptr) CHECK(err.find(failsafe_line) != std::string::npos);
  CHECK(err.find(landing_line) != std::string::npos);
  CHECK(err.find("landing -> landed: drone_landed") != std::string::npos);
  return err;
}
}  // namespace

TEST_CASE("quadtrackd: mocap stopped mid-flight hovers - then lands") {
  fly_into_fault({"sim.faults.mocap_blackout.at_s=8", "sim.faults.mocap_blackout.duration_s=6"},
                 "flying -> failsafe: mocap_stale", "failsafe -> landing: mocap_stale");
}

TEST_CASE("quadtrackd: navdata stopped mid-flight hovers - then lands") {
  fly_into_fault({"sim.faults.navdata_blackout.at_s=8", "sim.faults.navdata_blackout.duration_s=4"},
                 "flying -> failsafe: navdata_lost", "failsafe -> landing: navdata_lost");
}

TEST_CASE("quadtrackd: low battery lands") {
  // 33 % draining 4 %/s: below failsafe.battery_land_pct (25) about 2 s after
  // the motors start, before the fake drone's own cut-off at 20 %.
  fly_into_fault({"sim.drone.battery_pct=33", "sim.drone.battery_drain_pct_per_min=240"}, nullptr,
                 "-> landing: battery_low");
}
