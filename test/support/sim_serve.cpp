#include "support/sim_serve.hpp"

#include <cstdio>

namespace quadtrack::test {
namespace {

std::vector<std::string> serve_args(double duration_s, const std::vector<std::string>& extra,
                                    const std::string& truth_path) {
  std::vector<std::string> args = {"serve",
                                   "--config",
                                   QUADTRACK_SOURCE_DIR "/config/sim.yaml",
                                   "--set",
                                   "drone.at_port=0",
                                   "--set",
                                   "drone.navdata_port=0",
                                   "--set",
                                   "sim.vrpn.port=0",
                                   "--duration",
                                   std::to_string(duration_s)};
  for (const auto& s : extra) {
    args.push_back("--set");
    args.push_back(s);
  }
  if (!truth_path.empty()) args.insert(args.end(), {"--truth", truth_path});
  return args;
}

}  // namespace

SimServe::SimServe(double duration_s, const std::vector<std::string>& extra_sets,
                   const std::string& truth_path)
    : process(QUADTRACK_BINARY_DIR "/quadtrack-sim",
              serve_args(duration_s, extra_sets, truth_path)) {}

bool SimServe::read_ports(std::chrono::milliseconds timeout) {
  const auto line = process.read_line(timeout);
  if (!line) return false;
  return std::sscanf(line->c_str(),
                     "quadtrack-sim serve: drone %*s at_port=%u navdata_port=%u vrpn_port=%u",
                     &at_port, &navdata_port, &vrpn_port) == 3;
}

std::vector<std::string> SimServe::client_sets(bool vrpn_tcp_only) const {
  return {"drone.at_port=" + std::to_string(at_port),
          "drone.navdata_port=" + std::to_string(navdata_port),
          std::string("mocap.tracker=drone1@") + (vrpn_tcp_only ? "tcp://" : "") +
              "127.0.0.1:" + std::to_string(vrpn_port)};
}

}  // namespace quadtrack::test
