#include "quadtrack/mocap/client_settings.hpp"

#include "quadtrack/config/ipv4_literal.hpp"
#include "quadtrack/config/schema.hpp"

namespace quadtrack::mocap {

namespace {

constexpr int kMaxSensor = 65535;

std::int32_t parse_sensor(const YAML::Node& node, const std::string& key) {
  if (!node.IsDefined() || node.IsNull()) return 0;
  int value = -1;
  try {
    value = node.as<int>();
  } catch (const YAML::Exception&) {
    throw config::ConfigError(key, "expected an integer");
  }
  if (value < 0 || value > kMaxSensor) {
    throw config::ConfigError(key, std::to_string(value) + " is out of range [0, 65535]");
  }
  return value;
}

// `extra_trackers: [{name: target, sensor: 0}, ...]` (a plain string means sensor 0).
void read_extra_trackers(const config::Config& config, const std::string& key,
                         std::vector<Subscription>& out) {
  const YAML::Node list = config.node(key);
  if (!list.IsDefined() || list.IsNull()) return;
  if (!list.IsSequence()) throw config::ConfigError(key, "expected a list of {name, sensor}");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string item_key = key + "[" + std::to_string(i) + "]";
    const YAML::Node item = list[i];
    Subscription subscription;
    if (item.IsScalar()) {
      subscription.tracker = item.Scalar();
    } else if (item.IsMap()) {
      for (const auto& entry : item) {
        const auto field = entry.first.as<std::string>();
        if (field != "name" && field != "sensor") {
          throw config::ConfigError(item_key + "." + field, "unknown key (misspelt?)");
        }
      }
      // IsDefined first: an absent key is an invalid node, whose IsScalar() throws.
      const YAML::Node name = item["name"];
      if (!name.IsDefined() || name.IsNull())
        throw config::ConfigError(item_key + ".name", "missing");
      if (!name.IsScalar()) throw config::ConfigError(item_key + ".name", "expected a string");
      subscription.tracker = name.Scalar();
      subscription.sensor = parse_sensor(item["sensor"], item_key + ".sensor");
    } else {
      throw config::ConfigError(item_key, "expected {name, sensor}");
    }
    if (subscription.tracker.empty() || subscription.tracker.size() > kVrpnMaxNameLength) {
      throw config::ConfigError(item_key + ".name", "must be 1..99 bytes");
    }
    out.push_back(subscription);
  }
}

}  // namespace

ClientSettings ClientSettings::from_config(const config::Config& config,
                                           const std::string& prefix) {
  const config::SchemaReader r(config, kClientSchema, prefix);
  ClientSettings s;
  const TrackerAddressResult parsed = parse_tracker_address(r.text("tracker"));
  if (!parsed.ok()) throw config::ConfigError(r.key("tracker"), parsed.error);
  s.server = parsed.address;
  s.subscriptions = {{s.server.name, r.integer("sensor")}};
  read_extra_trackers(config, prefix + ".extra_trackers", s.subscriptions);
  s.frame = FrameSettings::from_config(config, prefix + ".frame");

  s.local_address = r.text("local_address");
  if (!s.local_address.empty()) {
    if (!config::is_ipv4_literal(s.local_address)) {
      throw config::ConfigError(r.key("local_address"),
                                "'" + s.local_address + "' is not an IPv4 address");
    }
  }
  s.local_tcp_port = static_cast<std::uint16_t>(r.integer("local_tcp_port"));
  s.local_udp_port = static_cast<std::uint16_t>(r.integer("local_udp_port"));
  s.request_interval_ms = r.integer("request_interval_ms");
  s.reconnect_initial_ms = r.integer("reconnect_initial_ms");
  s.reconnect_max_ms = r.integer("reconnect_max_ms", s.reconnect_initial_ms, 60000);
  s.handshake_timeout_ms = r.integer("handshake_timeout_ms");
  s.link_timeout_ms = r.integer("link_timeout_ms");
  s.ping_interval_ms = r.integer("ping_interval_ms");
  s.stale_ms = r.integer("stale_ms");
  return s;
}

}  // namespace quadtrack::mocap
