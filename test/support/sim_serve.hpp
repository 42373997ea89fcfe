// `quadtrack-sim serve` as a test fixture: config/sim.yaml on ephemeral
// loopback ports, with the ports read from its first stdout line. Killed and
// reaped on destruction (support/process.hpp).
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "support/process.hpp"

namespace quadtrack::test {

class SimServe {
 public:
  // `extra_sets` are more `--set key=value` assignments (e.g. sim.faults.*);
  // `truth_path`: `--truth FILE.csv`, the vehicle's true state (none if "").
  explicit SimServe(double duration_s, const std::vector<std::string>& extra_sets = {},
                    const std::string& truth_path = "");

  // Reads the "quadtrack-sim serve: drone ... at_port=.. navdata_port=.. vrpn_port=.." line.
  bool read_ports(std::chrono::milliseconds timeout = std::chrono::seconds(10));

  // The --set assignments that point a client (session, VRPN client, quadtrackd) at it.
  std::vector<std::string> client_sets(bool vrpn_tcp_only = false) const;

  unsigned at_port = 0;
  unsigned navdata_port = 0;
  unsigned vrpn_port = 0;
  Process process;
};

}  // namespace quadtrack::test
