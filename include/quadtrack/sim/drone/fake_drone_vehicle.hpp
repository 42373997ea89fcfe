// The fake drone's airframe: flight states (landed -> taking off -> hovering /
// flying -> landing -> landed, emergency), battery, and the plant driven by
// PCMD. Knows nothing of the protocol: the link layer (fake_drone.hpp) feeds it
// the last accepted REF/PCMD and the CONFIG limits.
#pragma once

#include <memory>

#include "quadtrack/model/quadrotor_model.hpp"
#include "quadtrack/plant/vehicle_plant.hpp"
#include "quadtrack/sim/drone/fake_drone_settings.hpp"

namespace quadtrack::sim {

enum class VehicleMode : std::uint8_t {
  kLanded,
  kTakingOff,
  kHovering,  // position hold (PCMD flag 0, or commands stale)
  kFlying,    // moving under progressive commands
  kLanding,
  kEmergency,  // motors cut: falls, then lies on the ground
};

const char* to_string(VehicleMode mode);

// The drone's flight configuration, as CONFIG set it (SI units).
struct FakeDroneLimits {
  double euler_angle_max = 0.2094;  // rad (firmware default, indoor)
  double control_vz_max = 0.7;      // m/s
  double control_yaw = 1.745;       // rad/s
  double altitude_max = 3.0;        // m
  bool outdoor = false;
  bool flight_without_shell = false;
};

// What the vehicle is told each step.
struct VehicleInput {
  bool takeoff = false;                       // REF bit 9 (a level)
  bool progressive = false;                   // PCMD flag bit 0; false: hover
  model::Control u = model::Control::Zero();  // normalized, the controller's frame
};

// The true state of the simulated vehicle (for the mocap server and the tests).
struct VehicleTruth {
  double time_s = 0.0;                              // simulated time since start
  model::State state = model::State::Zero();        // [x, y, z, psi, vx_V, vy_V], world frame W
  model::Control applied = model::Control::Zero();  // normalized input acting on the plant
  VehicleMode mode = VehicleMode::kLanded;
  double battery_pct = 100.0;
  bool low_battery = false;
  double climb_rate = 0.0;        // m/s, dz/dt
  plant::NavdataReading navdata;  // what the drone's sensors report (tilt, yaw, velocities)
};

class FakeVehicle {
 public:
  explicit FakeVehicle(const FakeVehicleSettings& settings);

  void step(const VehicleInput& input, double dt);
  // REF bit 8 rising edge: enters emergency, or leaves it once on the ground.
  void toggle_emergency();
  // Rescales the plant's gains (keeps the state).
  void set_limits(const FakeDroneLimits& limits);
  // Faults: the air's velocity (world frame, m/s); the battery drops by `pct`;
  // set down where it is, landed (a power cycle).
  void set_wind(double x_m_s, double y_m_s) { plant_->set_wind(x_m_s, y_m_s); }
  void sag_battery(double pct);
  void set_down();

  const VehicleTruth& truth() const { return truth_; }
  const FakeDroneLimits& limits() const { return limits_; }
  VehicleMode mode() const { return truth_.mode; }
  bool airborne() const;

 private:
  void fly(const VehicleInput& input, double dt);
  void clamp_altitude();

  FakeVehicleSettings settings_;
  FakeDroneLimits limits_;
  std::unique_ptr<plant::VehiclePlant> plant_;  // plant.type
  VehicleTruth truth_;
  double mode_time_s_ = 0.0;  // time spent in the current mode
  double fall_speed_ = 0.0;   // m/s, while falling in emergency
};

}  // namespace quadtrack::sim
