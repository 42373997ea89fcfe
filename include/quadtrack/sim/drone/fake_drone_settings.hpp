// Settings of the fake AR.Drone (config section `sim.drone`, plant in `plant`;
// the network endpoint reads `drone.host` / `drone.at_port` / `drone.navdata_port`,
// the same keys the daemon sends to).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "quadtrack/plant/plant.hpp"
#include "quadtrack/sim/drone/fake_drone_schema.hpp"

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
  // s, TAKING OFF duration (climb to takeoff_altitude)
  double takeoff_s = kFakeDroneSchema.number("takeoff_s");
  // m, altitude reached by the take-off
  double takeoff_altitude_m = kFakeDroneSchema.number("takeoff_altitude_m");
  // m/s, LANDING descent rate
  double landing_speed_m_s = kFakeDroneSchema.number("landing_speed_m_s");
  // 1/s, how hard hover mode (PCMD flag 0) brakes to a stop
  double hover_brake_per_s = kFakeDroneSchema.number("hover_brake_per_s");
  double battery_pct = kFakeDroneSchema.number("battery_pct");  // %, battery at start
  // %/min while the motors run
  double battery_drain_pct_per_min = kFakeDroneSchema.number("battery_drain_pct_per_min");
  // %, below this: state bit 15, no take-off, lands
  double battery_low_pct = kFakeDroneSchema.number("battery_low_pct");
  // The limits the plant model was identified at: a PCMD drives the plant with
  // its gains scaled by (configured limit / these), so the drone's CONFIG matters.
  double model_euler_angle_max = kFakeDroneSchema.number("model_euler_angle_max");  // rad
  double model_control_vz_max = kFakeDroneSchema.number("model_control_vz_max");    // m/s
  double model_control_yaw = kFakeDroneSchema.number("model_control_yaw");          // rad/s
  plant::PlantSettings plant;

  static FakeVehicleSettings from_config(const config::Config& config, const std::string& prefix,
                                         const std::string& plant_prefix);
};

// Noise on the navdata the fake drone reports (its sensors: optical flow,
// IMU, ultrasound), one standard deviation each; 0 = exact. Velocities and
// altitude carry it only airborne (on the ground the real drone reports 0).
struct NavdataNoiseSettings {
  double velocity_m_s = kFakeDroneSchema.number("navdata_noise.velocity_m_s");  // vx, vy
  double tilt_deg = kFakeDroneSchema.number("navdata_noise.tilt_deg");          // theta, phi
  double altitude_m = kFakeDroneSchema.number("navdata_noise.altitude_m");
  std::uint64_t seed = kFakeDroneSchema.integer("navdata_noise.seed");
  bool any() const { return velocity_m_s > 0 || tilt_deg > 0 || altitude_m > 0; }
};

// The drone's link rules (docs/protocols/ardrone.md §2.1, §3.6-3.8, §5, §6).
struct FakeDroneSettings {
  // no command this long: state bit 30 (until AT*COMWDG)
  int watchdog_ms = kFakeDroneSchema.integer("watchdog_ms");
  // a PCMD is held this long, then the drone hovers
  int command_hold_ms = kFakeDroneSchema.integer("command_hold_ms");
  // no command this long: client dropped, navdata stops
  int drop_after_ms = kFakeDroneSchema.integer("drop_after_ms");
  double demo_rate_hz = kFakeDroneSchema.number("demo_rate_hz");  // Hz, navdata rate in demo mode
  double full_rate_hz = kFakeDroneSchema.number("full_rate_hz");  // Hz, navdata rate in full mode
  // a dropped client must redo the navdata_demo handshake
  bool bootstrap_after_drop = kFakeDroneSchema.flag("bootstrap_after_drop");
  // A multi-config session left active by another tool ("00000000" = none): CONFIGs
  // without CONFIG_IDS are then ignored.
  std::string initial_session_id{kFakeDroneSchema.text("initial_session_id")};
  NavdataNoiseSettings navdata_noise;  // <prefix>.navdata_noise.*
  FakeVehicleSettings vehicle;

  // Reads `<prefix>.watchdog_ms` ... (prefix "sim.drone") and the plant at `plant_prefix`.
  static FakeDroneSettings from_config(const config::Config& config,
                                       const std::string& prefix = "sim.drone",
                                       const std::string& plant_prefix = "plant");
};

// Where the fake drone listens: the daemon's own `drone.*` keys (port 0 = ephemeral).
struct FakeDroneEndpointSettings {
  std::string address{kFakeDroneEndpointSchema.text("host")};  // drone.host
  int at_port = kFakeDroneEndpointSchema.integer("at_port");            // drone.at_port
  int navdata_port = kFakeDroneEndpointSchema.integer("navdata_port");  // drone.navdata_port
  // sim.drone.update_rate_hz: vehicle and link update rate
  double update_rate_hz = kFakeDroneSchema.number("update_rate_hz");
  FakeDroneSettings drone;

  static FakeDroneEndpointSettings from_config(const config::Config& config);
};

}  // namespace quadtrack::sim
