// Settings of the simulator's VRPN server (config section `sim.vrpn`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "quadtrack/mocap/frames.hpp"
#include "quadtrack/sim/mocap/frame_error.hpp"
#include "quadtrack/sim/mocap/vrpn_server_schema.hpp"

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
  // IPv4 to bind, TCP and UDP ("0.0.0.0": every interface)
  std::string address{kVrpnServerSchema.text("address")};
  // TCP listener and UDP request port (0: ephemeral)
  std::uint16_t port = kVrpnServerSchema.integer("port");
  double rate_hz = kVrpnServerSchema.number("rate_hz");  // report rate
  std::vector<VrpnTrackerSpec> trackers{VrpnTrackerSpec{}};
  mocap::FrameSettings frame;      // the mocap frame the poses are published in
  FrameErrorSettings frame_error;  // a setup mistake the poses carry (none by default)
  double position_noise_m = kVrpnServerSchema.number("position_noise_m");  // std. dev. per axis
  // std. dev. of a rotation about world z
  double yaw_noise_rad = kVrpnServerSchema.number("yaw_noise_rad");
  // per tracker and report cycle: start a dropout
  double dropout_probability = kVrpnServerSchema.number("dropout_probability");
  // report cycles one dropout lasts
  int dropout_cycles = kVrpnServerSchema.integer("dropout_cycles");
  std::uint64_t noise_seed = kVrpnServerSchema.integer("noise_seed");
  // Call back only the address a request came from (the reference dials any
  // address written in the request; a simulator need not reflect traffic).
  bool callback_same_source = kVrpnServerSchema.flag("callback_same_source");
  int max_links = kVrpnServerSchema.integer("max_links");  // as the reference

  // Reads `<prefix>.address`, `.port`, `.rate_hz`, `.trackers` ([{name, sensors}]),
  // `.frame.*`, `.position_noise_m`, ...; throws config::ConfigError naming the key.
  static VrpnServerSettings from_config(const config::Config& config, const std::string& prefix);
};

}  // namespace quadtrack::sim
