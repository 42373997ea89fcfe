// Settings of the AR.Drone link (config section `drone`): where the drone is,
// the session's timing and time-outs, the multi-config ids and the flight
// limits the session writes to the drone at every (re)connect.
#pragma once

#include <chrono>
#include <string>

#include "quadtrack/ardrone/session/session_schema.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::ardrone {

// Flight limits, SI inside; the session converts them to the drone's units
// (mm/s, mm) when it writes them (docs/protocols/ardrone.md §4).
struct FlightLimits {
  // Defaults and ranges: ardrone/session/session_schema.hpp.
  double euler_angle_max = kFlightLimitsSchema.number(
      "euler_angle_max");  // rad, control:euler_angle_max: full PCMD roll/pitch
  double control_vz_max = kFlightLimitsSchema.number(
      "control_vz_max");  // m/s, control:control_vz_max (sent in mm/s): full PCMD gaz
  double control_yaw =
      kFlightLimitsSchema.number("control_yaw");  // rad/s, control:control_yaw: full PCMD yaw
  double altitude_max =
      kFlightLimitsSchema.number("altitude_max");      // m, control:altitude_max (sent in mm)
  bool outdoor = kFlightLimitsSchema.flag("outdoor");  // control:outdoor
  bool flight_without_shell = kFlightLimitsSchema.flag("flight_without_shell");

  // Reads `<prefix>.euler_angle_max` ... (prefix "drone.limits").
  static FlightLimits from_config(const config::Config& config, const std::string& prefix);
};

struct SessionSettings {
  // Defaults and ranges: ardrone/session/session_schema.hpp.
  std::string host{
      kSessionSchema.text("host")};  // the drone's IPv4 address (an address, never a name)
  int at_port = kSessionSchema.integer("at_port");            // drone's AT command port
  int navdata_port = kSessionSchema.integer("navdata_port");  // drone's navdata port
  std::string local_address{
      kSessionSchema.text("local_address")};  // local sockets bind here, on ephemeral ports

  int period_ms = kSessionSchema.integer("period_ms");  // REF + PCMD send period
  // The AT send-rate ceiling: a tick that would send sooner than this after
  // the last AT datagram leaves its command to the next one (a backlog of
  // poses must not burst into the drone's small command buffer). 0: none.
  int min_at_interval_ms = kSessionSchema.integer("min_at_interval_ms");
  int trigger_interval_ms = kSessionSchema.integer(
      "trigger_interval_ms");  // navdata trigger repeat while no navdata arrives
  int connect_timeout_ms = kSessionSchema.integer(
      "connect_timeout_ms");  // no navdata this long: report an error (and keep trying)
  int link_degraded_ms = kSessionSchema.integer(
      "link_degraded_ms");  // no valid navdata this long: hover and re-trigger
  int link_lost_ms = kSessionSchema.integer(
      "link_lost_ms");  // no valid navdata this long: re-establish the session
  int command_timeout_ms =
      kSessionSchema.integer("command_timeout_ms");  // a setpoint older than this decays to hover
  int config_ack_timeout_ms =
      kSessionSchema.integer("config_ack_timeout_ms");  // per CONFIG: ACK set, then ACK cleared
  int config_retries =
      kSessionSchema.integer("config_retries");  // resends of one CONFIG before reporting it failed
  int takeoff_start_timeout_ms = kSessionSchema.integer(
      "takeoff_start_timeout_ms");  // REF takeoff -> TAKING OFF (or airborne)
  int takeoff_timeout_ms =
      kSessionSchema.integer("takeoff_timeout_ms");  // REF takeoff -> HOVERING / FLYING
  int land_timeout_ms = kSessionSchema.integer("land_timeout_ms");  // REF land -> LANDED
  int emergency_timeout_ms =
      kSessionSchema.integer("emergency_timeout_ms");  // REF bit 8 held -> emergency bit 31 changes
  int min_takeoff_battery_pct = kSessionSchema.integer(
      "min_takeoff_battery_pct");  // %, take-off refused below (navdata battery)

  bool navdata_demo =
      kSessionSchema.flag("navdata_demo");  // true: demo navdata (15 Hz); false: full (200 Hz)
  // Multi-configuration ids (8 hex digits each), sent as CONFIG_IDS before every CONFIG.
  std::string session_id{kSessionSchema.text("session_id")};
  std::string profile_id{kSessionSchema.text("profile_id")};
  std::string application_id{kSessionSchema.text("application_id")};
  FlightLimits limits;

  std::chrono::milliseconds period() const { return std::chrono::milliseconds(period_ms); }

  // Reads `<prefix>.host`, `<prefix>.at_port`, ... (prefix "drone"); throws
  // config::ConfigError naming the key on a bad value.
  static SessionSettings from_config(const config::Config& config,
                                     const std::string& prefix = "drone");
};

}  // namespace quadtrack::ardrone
