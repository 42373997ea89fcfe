#include "quadtrack/sim/drone/fake_drone_settings.hpp"

#include <algorithm>
#include <asio/ip/address_v4.hpp>
#include <cctype>
#include <system_error>

#include "quadtrack/config/config.hpp"

namespace quadtrack::sim {

bool detail::is_config_id(std::string_view text) {
  return text.size() == 8 && std::all_of(text.begin(), text.end(), [](char c) {
           return std::isxdigit(static_cast<unsigned char>(c)) != 0;
         });
}

FakeVehicleSettings FakeVehicleSettings::from_config(const config::Config& config,
                                                     const std::string& prefix,
                                                     const std::string& plant_prefix) {
  const FakeVehicleSettings d;
  FakeVehicleSettings s;
  const auto key = [&](const char* name) { return prefix + "." + name; };
  s.takeoff_s = config.get_double(key("takeoff_s"), d.takeoff_s, 0.1, 30.0);
  s.takeoff_altitude_m =
      config.get_double(key("takeoff_altitude_m"), d.takeoff_altitude_m, 0.1, 5.0);
  s.landing_speed_m_s = config.get_double(key("landing_speed_m_s"), d.landing_speed_m_s, 0.05, 5.0);
  s.hover_brake_per_s =
      config.get_double(key("hover_brake_per_s"), d.hover_brake_per_s, 0.1, 100.0);
  s.battery_pct = config.get_double(key("battery_pct"), d.battery_pct, 0.0, 100.0);
  s.battery_drain_pct_per_min =
      config.get_double(key("battery_drain_pct_per_min"), d.battery_drain_pct_per_min, 0.0, 6000.0);
  s.battery_low_pct = config.get_double(key("battery_low_pct"), d.battery_low_pct, 0.0, 100.0);
  s.model_euler_angle_max =
      config.get_double(key("model_euler_angle_max"), d.model_euler_angle_max, 0.01, 0.52);
  s.model_control_vz_max =
      config.get_double(key("model_control_vz_max"), d.model_control_vz_max, 0.05, 2.0);
  s.model_control_yaw = config.get_double(key("model_control_yaw"), d.model_control_yaw, 0.1, 6.11);
  s.plant = plant::PlantSettings::from_config(config, plant_prefix);
  return s;
}

FakeDroneSettings FakeDroneSettings::from_config(const config::Config& config,
                                                 const std::string& prefix,
                                                 const std::string& plant_prefix) {
  const FakeDroneSettings d;
  FakeDroneSettings s;
  const auto key = [&](const char* name) { return prefix + "." + name; };
  s.watchdog_ms = config.get_int(key("watchdog_ms"), d.watchdog_ms, 1, 10000);
  s.command_hold_ms = config.get_int(key("command_hold_ms"), d.command_hold_ms, 1, 10000);
  s.drop_after_ms = config.get_int(key("drop_after_ms"), d.drop_after_ms, 10, 60000);
  s.demo_rate_hz = config.get_double(key("demo_rate_hz"), d.demo_rate_hz, 1.0, 1000.0);
  s.full_rate_hz = config.get_double(key("full_rate_hz"), d.full_rate_hz, 1.0, 1000.0);
  s.bootstrap_after_drop = config.get_bool(key("bootstrap_after_drop"), d.bootstrap_after_drop);
  s.initial_session_id = config.get_string(key("initial_session_id"), d.initial_session_id);
  if (!detail::is_config_id(s.initial_session_id))
    throw config::ConfigError(key("initial_session_id"),
                              "'" + s.initial_session_id + "' is not an id of 8 hex digits");
  NavdataNoiseSettings& n = s.navdata_noise;
  n.velocity_m_s = config.get_double(key("navdata_noise.velocity_m_s"), n.velocity_m_s, 0.0, 1.0);
  n.tilt_deg = config.get_double(key("navdata_noise.tilt_deg"), n.tilt_deg, 0.0, 10.0);
  n.altitude_m = config.get_double(key("navdata_noise.altitude_m"), n.altitude_m, 0.0, 1.0);
  n.seed = static_cast<std::uint64_t>(
      config.get_int(key("navdata_noise.seed"), static_cast<int>(n.seed), 0, 1 << 30));
  s.vehicle = FakeVehicleSettings::from_config(config, prefix, plant_prefix);
  return s;
}

FakeDroneEndpointSettings FakeDroneEndpointSettings::from_config(const config::Config& config) {
  const FakeDroneEndpointSettings d;
  FakeDroneEndpointSettings s;
  s.address = config.get_string("drone.host", d.address);
  std::error_code error;
  (void)asio::ip::make_address_v4(s.address, error);
  if (error) throw config::ConfigError("drone.host", "'" + s.address + "' is not an IPv4 address");
  s.at_port = config.get_int("drone.at_port", d.at_port, 0, 65535);
  s.navdata_port = config.get_int("drone.navdata_port", d.navdata_port, 0, 65535);
  s.update_rate_hz = config.get_double("sim.drone.update_rate_hz", d.update_rate_hz, 10.0, 2000.0);
  s.drone = FakeDroneSettings::from_config(config);
  return s;
}

}  // namespace quadtrack::sim
