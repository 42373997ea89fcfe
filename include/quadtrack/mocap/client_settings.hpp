// Settings of the VRPN client (config section `mocap`).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "quadtrack/mocap/frames.hpp"
#include "quadtrack/mocap/mocap_schema.hpp"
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
  // Defaults and ranges: mocap/mocap_schema.hpp.
  // Server, mode and the primary tracker name (`mocap.tracker`).
  TrackerAddress server = parse_tracker_address(kClientSchema.text("tracker")).address;
  // What to read; index 0 is the primary tracker. from_config fills it from
  // `mocap.tracker` + `mocap.sensor`, then `mocap.extra_trackers`.
  std::vector<Subscription> subscriptions{{server.name, kClientSchema.integer("sensor")}};
  FrameSettings frame;  // `mocap.frame.*`: mocap frame -> world frame

  std::string local_address;  // call-back: IPv4 to listen on and announce ("" = auto)
  // call-back listen port and UDP report port (0 = ephemeral)
  std::uint16_t local_tcp_port = kClientSchema.integer("local_tcp_port");
  std::uint16_t local_udp_port = kClientSchema.integer("local_udp_port");
  // call-back requests repeat this often until called back
  int request_interval_ms = kClientSchema.integer("request_interval_ms");
  // back-off after a lost link, doubling...
  int reconnect_initial_ms = kClientSchema.integer("reconnect_initial_ms");
  int reconnect_max_ms = kClientSchema.integer("reconnect_max_ms");  // ...up to this
  // TCP connect + cookie exchange
  int handshake_timeout_ms = kClientSchema.integer("handshake_timeout_ms");
  // nothing received for this long: reconnect (0 = never)
  int link_timeout_ms = kClientSchema.integer("link_timeout_ms");
  int ping_interval_ms = kClientSchema.integer("ping_interval_ms");  // liveness ping (0 = none)
  int stale_ms = kClientSchema.integer("stale_ms");  // a pose older than this is stale

  // Reads `<prefix>.tracker`, `.sensor`, `.extra_trackers`, `.frame.*` and the
  // keys above; throws config::ConfigError naming the key, value and limit.
  static ClientSettings from_config(const config::Config& config, const std::string& prefix);
};

}  // namespace quadtrack::mocap
