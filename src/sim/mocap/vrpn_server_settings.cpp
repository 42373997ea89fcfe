#include "quadtrack/sim/mocap/vrpn_server_settings.hpp"

#include <asio/ip/address_v4.hpp>
#include <set>

#include "quadtrack/config/config.hpp"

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
  VrpnServerSettings s;
  const std::string address_key = prefix + ".address";
  s.address = config.get_string(address_key, s.address);
  asio::error_code error;
  (void)asio::ip::make_address_v4(s.address, error);
  if (error) throw config::ConfigError(address_key, "'" + s.address + "' is not an IPv4 address");
  s.port = static_cast<std::uint16_t>(config.get_int(prefix + ".port", s.port, 0, 65535));
  s.rate_hz = config.get_double(prefix + ".rate_hz", s.rate_hz, 1, 1000);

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
  // get_enum names the allowed values; frame_error_from_string knows each of them.
  s.frame_error.error = *frame_error_from_string(config.get_enum(
      prefix + ".frame_error", to_string(s.frame_error.error),
      {"none", "yaw_90", "yaw_180", "swap_xy", "mirror_x", "y_up", "tilt_10", "swap_body"}));
  s.frame_error.at_s =
      config.get_double(prefix + ".frame_error_at_s", s.frame_error.at_s, 0, 86400);
  const auto& o = s.frame_error.offset_m;
  const auto offset =
      config.get_doubles(prefix + ".frame_error_offset_m", {o.x(), o.y(), o.z()}, -100, 100);
  s.frame_error.offset_m = Eigen::Vector3d(offset[0], offset[1], offset[2]);
  s.position_noise_m = config.get_double(prefix + ".position_noise_m", s.position_noise_m, 0, 1);
  s.yaw_noise_rad = config.get_double(prefix + ".yaw_noise_rad", s.yaw_noise_rad, 0, 1);
  s.dropout_probability =
      config.get_double(prefix + ".dropout_probability", s.dropout_probability, 0, 1);
  s.dropout_cycles = config.get_int(prefix + ".dropout_cycles", s.dropout_cycles, 1, 100000);
  s.noise_seed = static_cast<std::uint64_t>(
      config.get_int(prefix + ".noise_seed", static_cast<int>(s.noise_seed), 0, 1 << 30));
  s.callback_same_source =
      config.get_bool(prefix + ".callback_same_source", s.callback_same_source);
  s.max_links = config.get_int(prefix + ".max_links", s.max_links, 1, 256);
  return s;
}

}  // namespace quadtrack::sim
