// Settings of the simulator's VRPN server (config section `sim.vrpn`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "quadtrack/mocap/frames.hpp"
#include "quadtrack/sim/mocap/frame_error.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::sim {

// One tracker device: its sender name and how many sensors (0..sensors-1) it reports.
struct VrpnTrackerSpec {
  std::string name = "drone1";
  std::int32_t sensors = 1;
};

struct VrpnServerSettings {
  std::string address = "127.0.0.1";  // IPv4 to bind, TCP and UDP ("0.0.0.0": every interface)
  std::uint16_t port = 3883;          // TCP listener and UDP request port (0: ephemeral)
  double rate_hz = 100;               // report rate
  std::vector<VrpnTrackerSpec> trackers{VrpnTrackerSpec{}};
  mocap::FrameSettings frame;      // the mocap frame the poses are published in
  FrameErrorSettings frame_error;  // a setup mistake the poses carry (none by default)
  double position_noise_m = 0;     // std. dev. per axis
  double yaw_noise_rad = 0;        // std. dev. of a rotation about world z
  double dropout_probability = 0;  // per tracker and report cycle: start a dropout
  int dropout_cycles = 1;          // report cycles one dropout lasts
  std::uint64_t noise_seed = 1;
  // Call back only the address a request came from (the reference dials any
  // address written in the request; a simulator need not reflect traffic).
  bool callback_same_source = true;
  int max_links = 256;  // as the reference

  // Reads `<prefix>.address`, `.port`, `.rate_hz`, `.trackers` ([{name, sensors}]),
  // `.frame.*`, `.position_noise_m`, ...; throws config::ConfigError naming the key.
  static VrpnServerSettings from_config(const config::Config& config, const std::string& prefix);
};

}  // namespace quadtrack::sim
