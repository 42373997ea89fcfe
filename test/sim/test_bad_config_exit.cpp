// A bad config stops `quadtrack-sim run` and `quadtrack-sim serve` with exit
// 78 (EX_CONFIG) and exactly one line on stderr naming the key: the loader's
// regression inputs (test/data/config/bad/), wrong types, every
// control.nmpc.* key out of range, and files that cannot be read.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "support/process.hpp"

namespace {

const std::string kBad = QUADTRACK_DATA_DIR "/config/bad/";
const std::string kSquare = QUADTRACK_SOURCE_DIR "/config/square.yaml";

struct Outcome {
  int exit_code = -1;  // -1: killed by a signal (or by the time bound)
  std::string err;
};

// Runs quadtrack-sim with `args`, stderr captured; killed after 60 s (a bound
// so that a hang fails instead of blocking ctest).
Outcome run_sim(const std::vector<std::string>& args) {
  const auto result = quadtrack::test::run_process(QUADTRACK_BINARY_DIR "/quadtrack-sim", args,
                                                   std::chrono::seconds(60));
  Outcome outcome;
  outcome.exit_code = result.status.exited && !result.timed_out ? result.status.code : -1;
  outcome.err = result.err;
  return outcome;
}

// Ports for serve, so that a config that loads does not bind fixed ports.
std::vector<std::string> serve_args(const std::string& config,
                                    std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"serve",
                                "--config",
                                config,
                                "--set",
                                "drone.at_port=0",
                                "--set",
                                "drone.navdata_port=0",
                                "--set",
                                "sim.vrpn.port=0",
                                "--duration",
                                "1"};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

std::vector<std::string> run_args(const std::string& config, std::vector<std::string> extra = {}) {
  std::vector<std::string> args{"run", "--config", config};
  args.insert(args.end(), extra.begin(), extra.end());
  return args;
}

// Exit 78, and stderr is exactly "<prefix>config error: <message>\n".
void check_config_error(const Outcome& outcome, const std::string& prefix,
                        const std::string& message_start) {
  INFO("stderr: " << outcome.err);
  CHECK(outcome.exit_code == 78);
  CHECK(std::count(outcome.err.begin(), outcome.err.end(), '\n') == 1);
  CHECK(outcome.err.ends_with("\n"));
  CHECK_THAT(outcome.err, Catch::StartsWith(prefix + "config error: " + message_start));
}

const std::string kRun = "quadtrack-sim: ";
const std::string kServe = "quadtrack-sim serve: ";

}  // namespace

TEST_CASE("run and serve exit 78 with one line on the fuzzer's malformed files") {
  struct Case {
    const char* file;
    const char* message_start;  // the key and, where short, what is wrong
  };
  const Case cases[] = {
      {"key-null.yaml", "config: a key is a map, not a plain name"},
      {"key-list.yaml", "config: a key is a list, not a plain name"},
      {"key-map-nested.yaml", "control.nmpc: a key is a map, not a plain name"},
      {"alias-self.yaml", "a.b: alias refers to a node that holds it"},
      {"alias-self-list.yaml", "a[1]: alias refers to a node that holds it"},
      {"alias-fanout.yaml", "l4[0][6][8][8][8]: more than 20000 values"},
      {"alias-fanout-map.yaml", "l4.a.g.i.i.i: more than 20000 values"},
      {"deep-maps.yaml", "a.a.a.a"},
      {"deep-lists.yaml", "config: "},
      {"key-repeated.yaml", "control.nmpc.steps: key repeated"},
      {"key-dotted.yaml", "config: key 'control.nmpc.steps' contains '.'"},
      {"key-empty.yaml", "control: empty key"},
      {"top-list.yaml", "config: "},
      {"yaml-syntax.yaml", "config: "},
      {"extends-list.yaml", "extends: "},
      {"extends-missing.yaml", "extends: cannot read file"},
      {"extends-self.yaml", "extends: cycle: "},
      {"extends-cycle-a.yaml", "extends: cycle: "},
  };
  for (const auto& c : cases) {
    INFO(c.file);
    check_config_error(run_sim(run_args(kBad + c.file)), kRun, c.message_start);
    check_config_error(run_sim(serve_args(kBad + c.file)), kServe, c.message_start);
  }
}

TEST_CASE("run exits 78 naming the key for wrong types and a value with control characters") {
  check_config_error(run_sim(run_args(kBad + "bool-wrong.yaml")), kRun,
                     "control.nmpc.feedforward_velocity: expected true or false, got '3'");
  check_config_error(run_sim(run_args(kBad + "bool-list.yaml")), kRun,
                     "control.nmpc.feedforward_input: expected true or false");
  check_config_error(run_sim(run_args(kBad + "int-fraction.yaml")), kRun,
                     "control.nmpc.steps: expected an integer, got '2.5'");
  check_config_error(run_sim(run_args(kBad + "int-huge.yaml")), kRun,
                     "control.nmpc.steps: expected an integer");
  check_config_error(run_sim(run_args(kBad + "int-map.yaml")), kRun,
                     "control.nmpc.steps: expected an integer");
  check_config_error(run_sim(run_args(kBad + "value-control-chars.yaml")), kRun,
                     "control.nmpc.jacobian: 'ana\\nlytic\\x07' is not one of");
}

TEST_CASE("serve exits 78 naming the key for wrong types of its own keys") {
  check_config_error(run_sim(serve_args(kSquare, {"--set", "sim.drone.bootstrap_after_drop=3"})),
                     kServe, "sim.drone.bootstrap_after_drop: expected true or false, got '3'");
  check_config_error(run_sim(serve_args(kSquare, {"--set", "drone.at_port=1.5"})), kServe,
                     "drone.at_port: expected an integer, got '1.5'");
  check_config_error(run_sim(serve_args(kSquare, {"--set", "sim.vrpn.port=70000"})), kServe,
                     "sim.vrpn.port: 70000 is out of range [0, 65535]");
  check_config_error(run_sim(serve_args(kSquare, {"--set", "sim.drone.typo=1"})), kServe,
                     "sim.drone.typo: unknown key (misspelt?)");
  check_config_error(run_sim(serve_args(kSquare, {"--set", "x={? : 1}"})), kServe,
                     "x: a key is a map, not a plain name");
}

TEST_CASE("serve exits 78 naming the sim.faults key for bad fault values") {
  const std::pair<const char*, const char*> cases[] = {
      {"sim.faults.at.loss_probability=1.5", "sim.faults.at.loss_probability: "},
      {"sim.faults.navdata.corrupt_bytes=0", "sim.faults.navdata.corrupt_bytes: "},
      {"sim.faults.mocap.jitter_ms=5", "sim.faults.mocap.jitter_ms: "},  // above latency_ms 0
      {"sim.faults.reboot.airborne=yes please", "sim.faults.reboot.airborne: "},
      {"sim.faults.wind.velocity_m_s=[1, 2, 3]", "sim.faults.wind.velocity_m_s: "},
      {"sim.faults.spoof.address=drone.local", "sim.faults.spoof.address: "},
      {"sim.faults.mocap.lossprobability=0.1", "sim.faults.mocap.lossprobability: unknown key"},
  };
  for (const auto& [assignment, message] : cases) {
    INFO(assignment);
    check_config_error(run_sim(serve_args(kSquare, {"--set", assignment})), kServe, message);
  }
}

TEST_CASE("run exits 78 naming each control.nmpc key set out of range") {
  const std::pair<const char*, const char*> cases[] = {
      {"horizon_s", "0.001"},
      {"horizon_alpha", "0"},
      {"steps", "0"},
      {"gmres_iterations", "101"},
      {"zeta", "0"},
      {"q", "[1, 1, 1, 1, 1, -1]"},
      {"r", "[1, 1, 1, 0]"},
      {"qf", "[0, 0, 0]"},
      {"dummy_weight", "11"},
      {"jacobian", "numeric"},
      {"fd_step", "0.1"},
      {"max_dt_s", "0"},
      {"init_tolerance", "2"},
      {"init_max_iterations", "0"},
      {"init_gmres_iterations", "1001"},
      {"divergence_threshold", "0"},
      {"feedforward_velocity", "sometimes"},
      {"feedforward_input", "2"},
      {"feedforward_target_motion", "[]"},
      {"stpes", "20"},
  };
  for (const auto& [key, value] : cases) {
    const std::string full = std::string("control.nmpc.") + key;
    INFO(full << "=" << value);
    check_config_error(run_sim(run_args(kSquare, {"--set", full + "=" + value})), kRun,
                       full + ": ");
  }
}

TEST_CASE("run and serve exit 78 when the config file cannot be read") {
  check_config_error(run_sim(run_args("/nonexistent/quadtrack.yaml")), kRun,
                     "config: cannot read file '/nonexistent/quadtrack.yaml': No such file");
  check_config_error(run_sim(serve_args("/nonexistent/quadtrack.yaml")), kServe,
                     "config: cannot read file '/nonexistent/quadtrack.yaml': No such file");
  const std::string dir = QUADTRACK_BINARY_DIR "/test-bad-config-exit";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  check_config_error(run_sim(run_args(dir)), kRun,
                     "config: cannot read file '" + dir + "': is a directory");
  check_config_error(run_sim(serve_args("/dev/zero")), kServe,
                     "config: cannot read file '/dev/zero': not a regular file");
  // chmod 000; as root that does not stop reading, so a path through a
  // file (ENOTDIR) stands in for the file that cannot be opened.
  const std::string file = dir + "/secret.yaml";
  std::ofstream(file) << "mission: {type: hover}\n";
  REQUIRE(::chmod(file.c_str(), 0) == 0);
  std::string unreadable = file;
  std::string why = "Permission denied";
  if (::access(file.c_str(), R_OK) == 0) {
    WARN("running as root: chmod 000 does not stop reading; using a path through a file");
    unreadable = file + "/x.yaml";
    why = "Not a directory";
  }
  check_config_error(run_sim(run_args(unreadable)), kRun,
                     "config: cannot read file '" + unreadable + "': " + why);
  check_config_error(run_sim(serve_args(unreadable)), kServe,
                     "config: cannot read file '" + unreadable + "': " + why);
}
