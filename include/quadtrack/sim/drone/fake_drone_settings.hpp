// Settings of the fake AR.Drone (config section `sim.drone`, plant in `plant`;
// the network endpoint reads `drone.host` / `drone.at_port` / `drone.navdata_port`,
// the same keys the daemon sends to).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "quadtrack/plant/plant.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::sim {

namespace detail {
// A multi-config id: exactly 8 hex digits (docs/protocols/ardrone.md §3.7).
bool is_config_id(std::string_view text);
}  // namespace detail

// The simulated airframe: flight-state timing, battery and how PCMD drives the plant.
struct FakeVehicleSettings {
  double takeoff_s = 2.5;           // s, TAKING OFF duration (climb to takeoff_altitude)
  double takeoff_altitude_m = 1.0;  // m, altitude reached by the take-off
  double landing_speed_m_s = 0.5;   // m/s, LANDING descent rate
  double hover_brake_per_s = 4.0;   // 1/s, how hard hover mode (PCMD flag 0) brakes to a stop
  double battery_pct = 100.0;       // %, battery at start
  double battery_drain_pct_per_min = 8.0;  // %/min while the motors run
  double battery_low_pct = 20.0;           // %, below this: state bit 15, no take-off, lands
  // The limits the plant model was identified at: a PCMD drives the plant with
  // its gains scaled by (configured limit / these), so the drone's CONFIG matters.
  double model_euler_angle_max = 0.2094;  // rad
  double model_control_vz_max = 0.7;      // m/s
  double model_control_yaw = 1.745;       // rad/s
  plant::PlantSettings plant;

  static FakeVehicleSettings from_config(const config::Config& config, const std::string& prefix,
                                         const std::string& plant_prefix);
};

// Noise on the navdata the fake drone reports (its sensors: optical flow,
// IMU, ultrasound), one standard deviation each; 0 = exact. Velocities and
// altitude carry it only airborne (on the ground the real drone reports 0).
struct NavdataNoiseSettings {
  double velocity_m_s = 0.0;  // vx, vy
  double tilt_deg = 0.0;      // theta, phi
  double altitude_m = 0.0;
  std::uint64_t seed = 1;
  bool any() const { return velocity_m_s > 0 || tilt_deg > 0 || altitude_m > 0; }
};

// The drone's link rules (docs/protocols/ardrone.md §2.1, §3.6-3.8, §5, §6).
struct FakeDroneSettings {
  int watchdog_ms = 50;              // no command this long: state bit 30 (until AT*COMWDG)
  int command_hold_ms = 250;         // a PCMD is held this long, then the drone hovers
  int drop_after_ms = 2000;          // no command this long: client dropped, navdata stops
  double demo_rate_hz = 15.0;        // Hz, navdata rate in demo mode
  double full_rate_hz = 200.0;       // Hz, navdata rate in full mode
  bool bootstrap_after_drop = true;  // a dropped client must redo the navdata_demo handshake
  // A multi-config session left active by another tool ("00000000" = none): CONFIGs
  // without CONFIG_IDS are then ignored.
  std::string initial_session_id = "00000000";
  NavdataNoiseSettings navdata_noise;  // <prefix>.navdata_noise.*
  FakeVehicleSettings vehicle;

  // Reads `<prefix>.watchdog_ms` ... (prefix "sim.drone") and the plant at `plant_prefix`.
  static FakeDroneSettings from_config(const config::Config& config,
                                       const std::string& prefix = "sim.drone",
                                       const std::string& plant_prefix = "plant");
};

// Where the fake drone listens: the daemon's own `drone.*` keys (port 0 = ephemeral).
struct FakeDroneEndpointSettings {
  std::string address = "127.0.0.1";  // drone.host
  int at_port = 5556;                 // drone.at_port
  int navdata_port = 5554;            // drone.navdata_port
  double update_rate_hz = 200.0;      // sim.drone.update_rate_hz: vehicle and link update rate
  FakeDroneSettings drone;

  static FakeDroneEndpointSettings from_config(const config::Config& config);
};

}  // namespace quadtrack::sim
