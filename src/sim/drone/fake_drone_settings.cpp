#include "quadtrack/sim/drone/fake_drone_settings.hpp"

#include <algorithm>
#include <asio/ip/address_v4.hpp>
#include <cctype>
#include <system_error>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::sim {

bool detail::is_config_id(std::string_view text) {
  return text.size() == 8 && std::all_of(text.begin(), text.end(), [](char c) {
           return std::isxdigit(static_cast<unsigned char>(c)) != 0;
         });
}

FakeVehicleSettings FakeVehicleSettings::from_config(const config::Config& config,
                                                     const std::string& prefix,
                                                     const std::string& plant_prefix) {
  const config::SchemaReader r(config, kFakeDroneSchema, prefix);
  FakeVehicleSettings s;
  s.takeoff_s = r.number("takeoff_s");
  s.takeoff_altitude_m = r.number("takeoff_altitude_m");
  s.landing_speed_m_s = r.number("landing_speed_m_s");
  s.hover_brake_per_s = r.number("hover_brake_per_s");
  s.battery_pct = r.number("battery_pct");
  s.battery_drain_pct_per_min = r.number("battery_drain_pct_per_min");
  s.battery_low_pct = r.number("battery_low_pct");
  s.model_euler_angle_max = r.number("model_euler_angle_max");
  s.model_control_vz_max = r.number("model_control_vz_max");
  s.model_control_yaw = r.number("model_control_yaw");
  s.plant = plant::PlantSettings::from_config(config, plant_prefix);
  return s;
}

FakeDroneSettings FakeDroneSettings::from_config(const config::Config& config,
                                                 const std::string& prefix,
                                                 const std::string& plant_prefix) {
  const config::SchemaReader r(config, kFakeDroneSchema, prefix);
  FakeDroneSettings s;
  s.watchdog_ms = r.integer("watchdog_ms");
  s.command_hold_ms = r.integer("command_hold_ms");
  s.drop_after_ms = r.integer("drop_after_ms");
  s.demo_rate_hz = r.number("demo_rate_hz");
  s.full_rate_hz = r.number("full_rate_hz");
  s.bootstrap_after_drop = r.flag("bootstrap_after_drop");
  s.initial_session_id = r.text("initial_session_id");
  if (!detail::is_config_id(s.initial_session_id))
    throw config::ConfigError(r.key("initial_session_id"),
                              "'" + s.initial_session_id + "' is not an id of 8 hex digits");
  NavdataNoiseSettings& n = s.navdata_noise;
  n.velocity_m_s = r.number("navdata_noise.velocity_m_s");
  n.tilt_deg = r.number("navdata_noise.tilt_deg");
  n.altitude_m = r.number("navdata_noise.altitude_m");
  n.seed = static_cast<std::uint64_t>(r.integer("navdata_noise.seed"));
  s.vehicle = FakeVehicleSettings::from_config(config, prefix, plant_prefix);
  return s;
}

FakeDroneEndpointSettings FakeDroneEndpointSettings::from_config(const config::Config& config) {
  const config::SchemaReader r(config, kFakeDroneEndpointSchema, "drone");
  FakeDroneEndpointSettings s;
  s.address = r.text("host");
  std::error_code error;
  (void)asio::ip::make_address_v4(s.address, error);
  if (error) throw config::ConfigError(r.key("host"), "'" + s.address + "' is not an IPv4 address");
  s.at_port = r.integer("at_port");
  s.navdata_port = r.integer("navdata_port");
  s.update_rate_hz =
      config::SchemaReader(config, kFakeDroneSchema, "sim.drone").number("update_rate_hz");
  s.drone = FakeDroneSettings::from_config(config);
  return s;
}

}  // namespace quadtrack::sim
