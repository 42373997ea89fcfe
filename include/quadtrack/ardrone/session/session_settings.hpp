// Settings of the AR.Drone link (config section `drone`): where the drone is,
// the session's timing and time-outs, the multi-config ids and the flight
// limits the session writes to the drone at every (re)connect.
#pragma once

#include <chrono>
#include <string>

namespace quadtrack::config {
class Config;
}

namespace quadtrack::ardrone {

// Flight limits, SI inside; the session converts them to the drone's units
// (mm/s, mm) when it writes them (docs/protocols/ardrone.md §4).
struct FlightLimits {
  double euler_angle_max = 0.2094;    // rad, control:euler_angle_max: full PCMD roll/pitch
  double control_vz_max = 0.7;        // m/s, control:control_vz_max (sent in mm/s): full PCMD gaz
  double control_yaw = 1.745;         // rad/s, control:control_yaw: full PCMD yaw
  double altitude_max = 3.0;          // m, control:altitude_max (sent in mm)
  bool outdoor = false;               // control:outdoor
  bool flight_without_shell = false;  // control:flight_without_shell

  // Reads `<prefix>.euler_angle_max` ... (prefix "drone.limits").
  static FlightLimits from_config(const config::Config& config, const std::string& prefix);
};

struct SessionSettings {
  std::string host = "192.168.1.1";       // the drone's IPv4 address (an address, never a name)
  int at_port = 5556;                     // drone's AT command port
  int navdata_port = 5554;                // drone's navdata port
  std::string local_address = "0.0.0.0";  // local sockets bind here, on ephemeral ports

  int period_ms = 30;                   // REF + PCMD send period
  // The AT send-rate ceiling: a tick that would send sooner than this after
  // the last AT datagram leaves its command to the next one (a backlog of
  // poses must not burst into the drone's small command buffer). 0: none.
  int min_at_interval_ms = 5;
  int trigger_interval_ms = 200;        // navdata trigger repeat while no navdata arrives
  int connect_timeout_ms = 5000;        // no navdata this long: report an error (and keep trying)
  int link_degraded_ms = 300;           // no valid navdata this long: hover and re-trigger
  int link_lost_ms = 2000;              // no valid navdata this long: re-establish the session
  int command_timeout_ms = 250;         // a setpoint older than this decays to hover
  int config_ack_timeout_ms = 1000;     // per CONFIG: ACK set, then ACK cleared
  int config_retries = 2;               // resends of one CONFIG before reporting it failed
  int takeoff_start_timeout_ms = 1500;  // REF takeoff -> TAKING OFF (or airborne)
  int takeoff_timeout_ms = 8000;        // REF takeoff -> HOVERING / FLYING
  int land_timeout_ms = 8000;           // REF land -> LANDED
  int emergency_timeout_ms = 1000;      // REF bit 8 held -> emergency bit 31 changes
  int min_takeoff_battery_pct = 30;     // %, take-off refused below (navdata battery)

  bool navdata_demo = true;  // true: demo navdata (15 Hz); false: full (200 Hz)
  // Multi-configuration ids (8 hex digits each), sent as CONFIG_IDS before every CONFIG.
  std::string session_id = "5174a001";
  std::string profile_id = "5174a002";
  std::string application_id = "5174a003";
  FlightLimits limits;

  std::chrono::milliseconds period() const { return std::chrono::milliseconds(period_ms); }

  // Reads `<prefix>.host`, `<prefix>.at_port`, ... (prefix "drone"); throws
  // config::ConfigError naming the key on a bad value.
  static SessionSettings from_config(const config::Config& config,
                                     const std::string& prefix = "drone");
};

}  // namespace quadtrack::ardrone
