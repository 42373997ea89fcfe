#include "quadtrack/ardrone/session/session_settings.hpp"

#include <cctype>

#include "quadtrack/config/config.hpp"
#include "quadtrack/config/ipv4_literal.hpp"

namespace quadtrack::ardrone {
namespace {

std::string read_hex_id(const config::Config& config, const std::string& key,
                        const std::string& default_value) {
  std::string value = config.get_string(key, default_value);
  bool ok = value.size() == 8;
  for (const char c : value) ok = ok && std::isxdigit(static_cast<unsigned char>(c)) != 0;
  if (!ok) throw config::ConfigError(key, "'" + value + "' is not an id of 8 hex digits");
  return value;
}

// An IPv4 literal: the link must never resolve names (and so never reach an
// address nobody wrote down).
std::string read_address(const config::Config& config, const std::string& key,
                         const std::string& default_value) {
  std::string value = config.get_string(key, default_value);
  if (!config::is_ipv4_literal(value))
    throw config::ConfigError(key, "'" + value + "' is not an IPv4 address");
  return value;
}

}  // namespace

FlightLimits FlightLimits::from_config(const config::Config& config, const std::string& prefix) {
  const FlightLimits d;
  FlightLimits l;
  l.euler_angle_max = config.get_double(prefix + ".euler_angle_max", d.euler_angle_max, 0.0, 0.52);
  l.control_vz_max = config.get_double(prefix + ".control_vz_max", d.control_vz_max, 0.2, 2.0);
  l.control_yaw = config.get_double(prefix + ".control_yaw", d.control_yaw, 0.7, 6.11);
  l.altitude_max = config.get_double(prefix + ".altitude_max", d.altitude_max, 0.5, 100.0);
  l.outdoor = config.get_bool(prefix + ".outdoor", d.outdoor);
  l.flight_without_shell =
      config.get_bool(prefix + ".flight_without_shell", d.flight_without_shell);
  return l;
}

SessionSettings SessionSettings::from_config(const config::Config& config,
                                             const std::string& prefix) {
  const SessionSettings d;
  SessionSettings s;
  const auto key = [&](const char* name) { return prefix + "." + name; };
  s.host = read_address(config, key("host"), d.host);
  s.at_port = config.get_int(key("at_port"), d.at_port, 1, 65535);
  s.navdata_port = config.get_int(key("navdata_port"), d.navdata_port, 1, 65535);
  s.local_address = read_address(config, key("local_address"), d.local_address);
  s.period_ms = config.get_int(key("period_ms"), d.period_ms, 5, 200);
  s.min_at_interval_ms =
      config.get_int(key("min_at_interval_ms"), d.min_at_interval_ms, 0, s.period_ms);
  s.trigger_interval_ms =
      config.get_int(key("trigger_interval_ms"), d.trigger_interval_ms, 10, 5000);
  s.connect_timeout_ms =
      config.get_int(key("connect_timeout_ms"), d.connect_timeout_ms, 100, 600000);
  s.link_degraded_ms = config.get_int(key("link_degraded_ms"), d.link_degraded_ms, 50, 10000);
  s.link_lost_ms = config.get_int(key("link_lost_ms"), d.link_lost_ms, s.link_degraded_ms, 60000);
  s.command_timeout_ms = config.get_int(key("command_timeout_ms"), d.command_timeout_ms, 10, 10000);
  s.config_ack_timeout_ms =
      config.get_int(key("config_ack_timeout_ms"), d.config_ack_timeout_ms, 50, 10000);
  s.config_retries = config.get_int(key("config_retries"), d.config_retries, 0, 10);
  s.takeoff_start_timeout_ms =
      config.get_int(key("takeoff_start_timeout_ms"), d.takeoff_start_timeout_ms, 100, 30000);
  s.takeoff_timeout_ms = config.get_int(key("takeoff_timeout_ms"), d.takeoff_timeout_ms,
                                        s.takeoff_start_timeout_ms, 60000);
  s.land_timeout_ms = config.get_int(key("land_timeout_ms"), d.land_timeout_ms, 100, 60000);
  s.emergency_timeout_ms =
      config.get_int(key("emergency_timeout_ms"), d.emergency_timeout_ms, 50, 10000);
  s.min_takeoff_battery_pct =
      config.get_int(key("min_takeoff_battery_pct"), d.min_takeoff_battery_pct, 0, 100);
  s.navdata_demo = config.get_bool(key("navdata_demo"), d.navdata_demo);
  s.session_id = read_hex_id(config, key("session_id"), d.session_id);
  s.profile_id = read_hex_id(config, key("profile_id"), d.profile_id);
  s.application_id = read_hex_id(config, key("application_id"), d.application_id);
  s.limits = FlightLimits::from_config(config, key("limits"));
  return s;
}

}  // namespace quadtrack::ardrone
