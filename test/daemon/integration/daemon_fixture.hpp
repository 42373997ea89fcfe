// What the quadtrackd integration tests share: the programs, the sim preset,
// `quadtrack-sim serve` on ephemeral ports with the daemon's --set list for
// it, and waiting for a line of the daemon's stderr.
#pragma once

#include <stdlib.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "support/process.hpp"
#include "support/sim_serve.hpp"

namespace quadtrack::test {

inline const std::string kDaemon = QUADTRACK_BINARY_DIR "/quadtrackd";
inline const std::string kSim = QUADTRACK_BINARY_DIR "/quadtrack-sim";
inline const std::string kInspect = QUADTRACK_BINARY_DIR "/quadtrack-inspect";
inline const std::string kSimConfig = QUADTRACK_SOURCE_DIR "/config/sim.yaml";

inline std::string unique_dir() {
  char templ[] = "/tmp/quadtrackd-test-XXXXXX";
  const char* dir = ::mkdtemp(templ);
  REQUIRE(dir != nullptr);
  return dir;
}

// Serve (fake drone + VRPN at 100 Hz, 1 s take-off) and the daemon's --set list for it.
struct World {
  std::string dir = unique_dir();
  SimServe serve;
  // `truth`: the file name in `dir` for the serve's --truth CSV ("" = none).
  explicit World(const std::vector<std::string>& serve_sets = {}, double duration_s = 90,
                 const std::string& truth = "")
      : serve(duration_s, with_takeoff(serve_sets), truth.empty() ? "" : dir + "/" + truth) {
    REQUIRE(serve.read_ports());
  }
  static std::vector<std::string> with_takeoff(std::vector<std::string> sets) {
    sets.insert(sets.begin(), "sim.drone.takeoff_s=1.0");
    return sets;
  }
  std::vector<std::string> daemon_args(const std::vector<std::string>& sets,
                                       const std::string& config = kSimConfig) const {
    std::vector<std::string> args = {"--config", config};
    std::vector<std::string> all = serve.client_sets();
    all.push_back("daemon.socket=" + dir + "/ctl.sock");
    all.push_back("logging.flight_dir=" + dir);
    all.insert(all.end(), sets.begin(), sets.end());
    for (const auto& s : all) {
      args.push_back("--set");
      args.push_back(s);
    }
    return args;
  }
};

// Waits for a stderr line containing `text`.
inline bool saw(Process& p, const std::string& text, std::chrono::milliseconds limit) {
  return p
      .wait_for_line([&](const std::string& line) { return line.find(text) != std::string::npos; },
                     limit, true)
      .has_value();
}

// The number after `key` in `text` (-1 if `key` is not there).
inline double number_after(const std::string& text, const std::string& key) {
  const auto at = text.find(key);
  if (at == std::string::npos) return -1;
  return std::stod(text.substr(at + key.size()));
}

}  // namespace quadtrack::test
