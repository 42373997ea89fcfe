#include "quadtrack/sim/mocap/vrpn_server_settings.hpp"

#include <asio/ip/address_v4.hpp>
#include <set>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/sim/mocap/vrpn_server_schema.hpp"

namespace quadtrack::sim {

namespace {

constexpr int kMaxSensors = 64;
constexpr std::size_t kMaxNameLength = 99;  // the reference's 100 bytes with the NUL

VrpnTrackerSpec read_tracker(const YAML::Node& item, const std::string& key) {
  VrpnTrackerSpec spec;
  if (item.IsScalar()) {
    spec.name = item.Scalar();
  } else if (item.IsMap()) {
    for (const auto& entry : item) {
      const auto field = entry.first.as<std::string>();
      if (field != "name" && field != "sensors") {
        throw config::ConfigError(key + "." + field, "unknown key (misspelt?)");
      }
    }
    // IsDefined first: an absent key is an invalid node, whose IsScalar() throws.
    const YAML::Node name = item["name"];
    if (!name.IsDefined() || name.IsNull()) throw config::ConfigError(key + ".name", "missing");
    if (!name.IsScalar()) throw config::ConfigError(key + ".name", "expected a string");
    spec.name = name.Scalar();
    if (item["sensors"].IsDefined()) {
      int sensors = 0;
      try {
        sensors = item["sensors"].as<int>();
      } catch (const YAML::Exception&) {
        throw config::ConfigError(key + ".sensors", "expected an integer");
      }
      if (sensors < 1 || sensors > kMaxSensors) {
        throw config::ConfigError(key + ".sensors",
                                  std::to_string(sensors) + " is out of range [1, 64]");
      }
      spec.sensors = sensors;
    }
  } else {
    throw config::ConfigError(key, "expected {name, sensors}");
  }
  if (spec.name.empty() || spec.name.size() > kMaxNameLength) {
    throw config::ConfigError(key + ".name", "must be 1..99 bytes");
  }
  return spec;
}

}  // namespace

VrpnServerSettings VrpnServerSettings::from_config(const config::Config& config,
                                                   const std::string& prefix) {
  const config::SchemaReader r(config, kVrpnServerSchema, prefix);
  VrpnServerSettings s;
  s.address = r.text("address");
  asio::error_code error;
  (void)asio::ip::make_address_v4(s.address, error);
  if (error)
    throw config::ConfigError(r.key("address"), "'" + s.address + "' is not an IPv4 address");
  s.port = static_cast<std::uint16_t>(r.integer("port"));
  s.rate_hz = r.number("rate_hz");

  const std::string trackers_key = prefix + ".trackers";
  const YAML::Node list = config.node(trackers_key);
  if (list.IsDefined() && !list.IsNull()) {
    if (!list.IsSequence() || list.size() == 0) {
      throw config::ConfigError(trackers_key, "expected a non-empty list of {name, sensors}");
    }
    s.trackers.clear();
    std::set<std::string> names;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string key = trackers_key + "[" + std::to_string(i) + "]";
      s.trackers.push_back(read_tracker(list[i], key));
      if (!names.insert(s.trackers.back().name).second) {
        throw config::ConfigError(key + ".name", "'" + s.trackers.back().name + "' is repeated");
      }
    }
  }
  s.frame = mocap::FrameSettings::from_config(config, prefix + ".frame");
  // The schema's choices are frame_error_from_string's: each is one of them.
  s.frame_error.error = *frame_error_from_string(r.choice("frame_error"));
  s.frame_error.at_s = r.number("frame_error_at_s");
  const auto offset = r.list<3>("frame_error_offset_m");
  s.frame_error.offset_m = Eigen::Vector3d(offset[0], offset[1], offset[2]);
  s.position_noise_m = r.number("position_noise_m");
  s.yaw_noise_rad = r.number("yaw_noise_rad");
  s.dropout_probability = r.number("dropout_probability");
  s.dropout_cycles = r.integer("dropout_cycles");
  s.noise_seed = static_cast<std::uint64_t>(r.integer("noise_seed"));
  s.callback_same_source = r.flag("callback_same_source");
  s.max_links = r.integer("max_links");
  return s;
}

}  // namespace quadtrack::sim
