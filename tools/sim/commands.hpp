// The sub-commands of quadtrack-sim; each takes the arguments after its name
// and returns the process exit code.
#pragma once

#include <string>
#include <vector>

namespace quadtrack::sim_tool {

// `quadtrack-sim run`: flies a mission in-process, as fast as possible (tools/sim/run.cpp).
int run_command(const std::vector<std::string>& args);
// `quadtrack-sim serve`: the fake drone and the VRPN server on the network (tools/sim/serve.cpp).
int serve_command(const std::vector<std::string>& args);
// `quadtrack-sim tpc`: the TPC on one channel of a PT1 + dead-time loop (tools/sim/tpc.cpp).
int tpc_command(const std::vector<std::string>& args);

}  // namespace quadtrack::sim_tool
