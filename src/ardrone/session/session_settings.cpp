#include "quadtrack/ardrone/session/session_settings.hpp"

#include <cctype>
#include <string_view>

#include "quadtrack/config/ipv4_literal.hpp"
#include "quadtrack/config/schema.hpp"

namespace quadtrack::ardrone {
namespace {

std::string read_hex_id(const config::SchemaReader& r, std::string_view name) {
  std::string value = r.text(name);
  bool ok = value.size() == 8;
  for (const char c : value) ok = ok && std::isxdigit(static_cast<unsigned char>(c)) != 0;
  if (!ok) throw config::ConfigError(r.key(name), "'" + value + "' is not an id of 8 hex digits");
  return value;
}

// An IPv4 literal: the link must never resolve names (and so never reach an
// address nobody wrote down).
std::string read_address(const config::SchemaReader& r, std::string_view name) {
  std::string value = r.text(name);
  if (!config::is_ipv4_literal(value)) {
    throw config::ConfigError(r.key(name), "'" + value + "' is not an IPv4 address");
  }
  return value;
}

}  // namespace

FlightLimits FlightLimits::from_config(const config::Config& config, const std::string& prefix) {
  const config::SchemaReader r(config, kFlightLimitsSchema, prefix);
  FlightLimits l;
  l.euler_angle_max = r.number("euler_angle_max");
  l.control_vz_max = r.number("control_vz_max");
  l.control_yaw = r.number("control_yaw");
  l.altitude_max = r.number("altitude_max");
  l.outdoor = r.flag("outdoor");
  l.flight_without_shell = r.flag("flight_without_shell");
  return l;
}

SessionSettings SessionSettings::from_config(const config::Config& config,
                                             const std::string& prefix) {
  const config::SchemaReader r(config, kSessionSchema, prefix);
  constexpr int kAny = 0;  // a run-time lower bound below every table's
  SessionSettings s;
  s.host = read_address(r, "host");
  s.at_port = r.integer("at_port");
  s.navdata_port = r.integer("navdata_port");
  s.local_address = read_address(r, "local_address");
  s.period_ms = r.integer("period_ms");
  s.min_at_interval_ms = r.integer("min_at_interval_ms", kAny, s.period_ms);
  s.trigger_interval_ms = r.integer("trigger_interval_ms");
  s.connect_timeout_ms = r.integer("connect_timeout_ms");
  s.link_degraded_ms = r.integer("link_degraded_ms");
  s.link_lost_ms = r.integer("link_lost_ms", s.link_degraded_ms, 60000);
  s.command_timeout_ms = r.integer("command_timeout_ms");
  s.config_ack_timeout_ms = r.integer("config_ack_timeout_ms");
  s.config_retries = r.integer("config_retries");
  s.takeoff_start_timeout_ms = r.integer("takeoff_start_timeout_ms");
  s.takeoff_timeout_ms = r.integer("takeoff_timeout_ms", s.takeoff_start_timeout_ms, 60000);
  s.land_timeout_ms = r.integer("land_timeout_ms");
  s.emergency_timeout_ms = r.integer("emergency_timeout_ms");
  s.min_takeoff_battery_pct = r.integer("min_takeoff_battery_pct");
  s.navdata_demo = r.flag("navdata_demo");
  s.session_id = read_hex_id(r, "session_id");
  s.profile_id = read_hex_id(r, "profile_id");
  s.application_id = read_hex_id(r, "application_id");
  s.limits = FlightLimits::from_config(config, r.key("limits"));
  return s;
}

}  // namespace quadtrack::ardrone
