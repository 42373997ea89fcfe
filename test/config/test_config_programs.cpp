// Issue 25, items 5-8 as a user meets them: every program that loads a config
// (quadtrackd --check-config, quadtrack-sim run and serve, quadtrack-replay)
// stops with exit 78 and exactly one line naming the key, never an abort
// (134) or a hang. Each run is bounded (then killed: the check fails).
#include <sys/stat.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <nlohmann/json.hpp>
#include <vector>

#include "quadtrack/config/schema_json.hpp"
#include "quadtrack/daemon/app/daemon_schema.hpp"
#include "support/process.hpp"

namespace {

struct Program {
  const char* name;    // the prefix of its error line
  std::string binary;  // under the build directory
  std::vector<std::string> args;
};

const std::string kSim = QUADTRACK_SOURCE_DIR "/config/sim.yaml";

// Each program with --config FILE and the rest of its arguments (loopback,
// ephemeral ports where a config that loads would bind).
std::vector<Program> programs(const std::string& config) {
  return {
      {"quadtrackd: ", "quadtrackd", {"--check-config", "--config", config}},
      {"quadtrack-sim: ", "quadtrack-sim", {"run", "--config", config, "--duration", "0.1"}},
      {"quadtrack-sim serve: ",
       "quadtrack-sim",
       {"serve", "--config", config, "--set", "drone.at_port=0", "--set", "drone.navdata_port=0",
        "--set", "sim.vrpn.port=0", "--duration", "0.1"}},
      {"quadtrack-replay: ",
       "quadtrack-replay",
       {"--config", config, "--pcap", "/nonexistent/flight.pcap"}},
  };
}

struct Outcome {
  int exit_code = -1;  // -1: killed by a signal or by the bound
  std::string err;
};

Outcome run(const Program& program, const std::vector<std::string>& extra) {
  std::vector<std::string> args = program.args;
  args.insert(args.end(), extra.begin(), extra.end());
  const auto result = quadtrack::test::run_process(QUADTRACK_BINARY_DIR "/" + program.binary,
                                                   args, std::chrono::seconds(60));
  Outcome outcome;
  outcome.exit_code = result.status.exited && !result.timed_out ? result.status.code : -1;
  outcome.err = result.err;
  return outcome;
}

// Exit 78 and stderr exactly "<program>config error: <message...>\n".
void check_refused(const Program& program, const Outcome& outcome, const std::string& message) {
  INFO(program.name << " stderr: " << outcome.err);
  CHECK(outcome.exit_code == 78);
  CHECK(std::count(outcome.err.begin(), outcome.err.end(), '\n') == 1);
  CHECK_THAT(outcome.err, Catch::StartsWith(std::string(program.name) + "config error: " + message));
}

std::string scratch(const std::string& name) {
  const std::string dir = QUADTRACK_BINARY_DIR "/test-config-programs/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace

TEST_CASE("programs: a misspelt section stops every program with one line and exit 78") {
  for (const auto& program : programs(kSim)) {
    check_refused(program, run(program, {"--set", "geofense.max_m=[0.5,0.5,0.5]"}),
                  "geofense: unknown section (misspelt?)");
  }
  const std::string dir = scratch("sections");
  const std::string file = dir + "/typo.yaml";
  std::ofstream(file) << "extends: " << kSim << "\nfailsafes:\n  mocap_grace_ms: 100\n";
  for (const auto& program : programs(file))
    check_refused(program, run(program, {}), "failsafes: unknown section (misspelt?)");
}

TEST_CASE("programs: a list entry without its name is one line and not an abort") {
  // quadtrackd --check-config --config config/sim.yaml --set 'mocap.extra_trackers=[{}]'
  // aborted with an uncaught YAML::InvalidNode (exit 134).
  const auto list = programs(kSim);
  check_refused(list[0], run(list[0], {"--set", "mocap.extra_trackers=[{}]"}),
                "mocap.extra_trackers[0].name: missing");
  check_refused(list[3], run(list[3], {"--set", "mocap.extra_trackers=[{sensor: 1}]"}),
                "mocap.extra_trackers[0].name: missing");
  check_refused(list[2], run(list[2], {"--set", "sim.vrpn.trackers=[{}]"}),
                "sim.vrpn.trackers[0].name: missing");
  check_refused(list[1], run(list[1], {"--set", "mission.type=waypoints", "--set",
                                       "mission.waypoints.points=[{}]"}),
                "mission.waypoints.points[0]: expected [x, y, z] or [x, y, z, psi]");
}

TEST_CASE("programs: a FIFO named by the config neither blocks nor reads as empty") {
  const std::string dir = scratch("fifo");
  const std::string fifo = dir + "/fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const std::string refused = "cannot read file '" + fifo + "': not a regular file (a FIFO)";
  const auto list = programs(kSim);
  // mission.csv.file blocked quadtrackd for ever in open().
  for (const auto* program : {&list[0], &list[1], &list[3]}) {
    check_refused(*program,
                  run(*program, {"--set", "mission.type=csv", "--set", "mission.csv.file=" + fifo}),
                  "mission.csv.file: " + refused);
  }
  check_refused(list[2],
                run(list[2], {"--set", "sim.target.enabled=true", "--set", "sim.target.path=csv",
                              "--set", "sim.target.csv_file=" + fifo}),
                "sim.target.csv_file: " + refused);
  // extends: a FIFO read as an empty file.
  const std::string file = dir + "/on-fifo.yaml";
  std::ofstream(file) << "extends: fifo\n";
  for (const auto& program : programs(file))
    check_refused(program, run(program, {}), "extends: " + refused);
  // The config itself.
  for (const auto& program : programs(fifo)) check_refused(program, run(program, {}), "config: " + refused);
}

TEST_CASE("programs: /dev/zero as a mission CSV is refused unread") {
  for (const auto& program : programs(kSim)) {
    if (program.args.front() == "serve") continue;  // serve flies no mission
    check_refused(program,
                  run(program, {"--set", "mission.type=csv", "--set", "mission.csv.file=/dev/zero"}),
                  "mission.csv.file: cannot read file '/dev/zero': not a regular file");
  }
}

TEST_CASE("programs: extends on the command line and a key with a trailing dot are refused") {
  for (const auto& program : programs(kSim)) {
    check_refused(program, run(program, {"--set", "extends=default.yaml"}),
                  "extends: only a config file extends another");
    check_refused(program, run(program, {"--set", "control.rate_hz.=1"}),
                  "control.rate_hz.: empty component in key path");
  }
}

TEST_CASE("quadtrackd --print-schema: the schemas as JSON on stdout and exit 0") {
  const auto result = quadtrack::test::run_process(QUADTRACK_BINARY_DIR "/quadtrackd",
                                                   {"--print-schema"}, std::chrono::seconds(60));
  INFO("stderr: " << result.err);
  CHECK(result.status.exited);
  CHECK(result.status.code == 0);
  CHECK(result.err.empty());
  CHECK(result.out == quadtrack::config::schema_json(quadtrack::daemon::daemon_schema()));
  const auto json = nlohmann::json::parse(result.out);
  bool kp = false;
  for (const auto& key : json.at("keys"))
    kp = kp || (key.at("key") == "control.tpc.x.kp" && key.at("max") == 100.0);
  CHECK(kp);
}
