// Settings of the VRPN client (config section `mocap`).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "quadtrack/mocap/frames.hpp"
#include "quadtrack/mocap/tracker_address.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::mocap {

// One rigid body (sender name) and sensor number to read.
struct Subscription {
  std::string tracker;
  std::int32_t sensor = 0;

  // A report is this subscription's only if both its sender and its sensor are.
  bool matches(std::string_view sender, std::int32_t report_sensor) const {
    return report_sensor == sensor && sender == tracker;
  }
};

struct ClientSettings {
  // Server, mode and the primary tracker name (`mocap.tracker`).
  TrackerAddress server{"drone1", "127.0.0.1", kVrpnDefaultPort, ConnectionMode::kCallback};
  // What to read; index 0 is the primary tracker. from_config fills it from
  // `mocap.tracker` + `mocap.sensor`, then `mocap.extra_trackers`.
  std::vector<Subscription> subscriptions{{"drone1", 0}};
  FrameSettings frame;  // `mocap.frame.*`: mocap frame -> world frame

  std::string local_address;         // call-back: IPv4 to listen on and announce ("" = auto)
  std::uint16_t local_tcp_port = 0;  // call-back listen port (0 = ephemeral)
  std::uint16_t local_udp_port = 0;  // UDP report port (0 = ephemeral)
  int request_interval_ms = 1000;    // call-back requests repeat this often until called back
  int reconnect_initial_ms = 100;    // back-off after a lost link, doubling...
  int reconnect_max_ms = 2000;       // ...up to this
  int handshake_timeout_ms = 2000;   // TCP connect + cookie exchange
  int link_timeout_ms = 3000;        // nothing received for this long: reconnect (0 = never)
  int ping_interval_ms = 1000;       // liveness ping (0 = none)
  int stale_ms = 100;                // a pose older than this is stale

  // Reads `<prefix>.tracker`, `.sensor`, `.extra_trackers`, `.frame.*` and the
  // keys above; throws config::ConfigError naming the key, value and limit.
  static ClientSettings from_config(const config::Config& config, const std::string& prefix);
};

}  // namespace quadtrack::mocap
