// What a simulated vehicle is: which plant (`plant.type`), its coefficients,
// the mismatch knobs both plants share (velocity gain scale, actuation delay,
// input lag) and its sensors' noise. Read from config section `plant`.
#pragma once

#include <cstdint>
#include <string>

#include "quadtrack/model/flight_limits_schema.hpp"
#include "quadtrack/model/quadrotor_model.hpp"
#include "quadtrack/plant/plant_schema.hpp"
#include "quadtrack/plant/sensors.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::plant {

enum class PlantType : std::uint8_t {
  kPaper,     // eq. (3) with the paper's coefficients: the controller's own model
  kAttitude,  // the AR.Drone 2.0 through its attitude loop (tum_ardrone's identification)
};
const char* to_string(PlantType type);

// The drone's flight limits (CONFIG control:*) that scale a PCMD into tilt,
// climb rate and yaw rate, SI units. The session sends `drone.limits.*`.
struct PlantLimits {
  // rad, tilt at full PCMD roll/pitch
  double euler_angle_max = model::kFlightLimitsSchema.number("euler_angle_max");
  // m/s, climb rate at full PCMD gaz
  double control_vz_max = model::kFlightLimitsSchema.number("control_vz_max");
  // rad/s, yaw rate at full PCMD yaw
  double control_yaw = model::kFlightLimitsSchema.number("control_yaw");

  // Reads `<prefix>.euler_angle_max` ... with the daemon's defaults and ranges.
  static PlantLimits from_config(const config::Config& config, const std::string& prefix);
};

// The attitude plant's constants (Engel, Sturm, Cremers 2012, tum_ardrone) and sensors.
struct AttitudeCoefficients {
  double c1 = kPlantSchema.number("attitude.c1");  // 1/s, horizontal velocity response
  // m/s, velocity per unit of horizontal thrust component
  double c2 = kPlantSchema.number("attitude.c2");
  double c3 = kPlantSchema.number("attitude.c3");  // 1/s, tilt follows its command
  double c5 = kPlantSchema.number("attitude.c5");  // 1/s, yaw rate follows its command
  double c7 = kPlantSchema.number("attitude.c7");  // 1/s, climb rate follows its command
  // s, the mocap pose is this old when it arrives
  double mocap_latency_s = kPlantSchema.number("attitude.mocap_latency_s");
  // std. dev. of navdata's body velocities
  double velocity_noise_m_s = kPlantSchema.number("attitude.velocity_noise_m_s");
  // std. dev. of navdata's tilt and yaw
  double angle_noise_rad = kPlantSchema.number("attitude.angle_noise_rad");
};

struct PlantSettings {
  PlantType type = PlantType::kPaper;
  double rate_hz = kPlantSchema.number("rate_hz");  // RK4 integration rate
  model::ModelParameters model;   // the paper plant's own coefficients (default: the paper's)
  AttitudeCoefficients attitude;  // the attitude plant's
  // mismatch: horizontal acceleration per PCMD, x this
  double velocity_gain_scale = kPlantSchema.number("velocity_gain_scale");
  // first-order lag on the applied inputs (0 = none)
  double input_lag_s = kPlantSchema.number("input_lag_s");
  // pure delay between command and actuation
  double actuation_delay_s = kPlantSchema.number("actuation_delay_s");
  // std. dev. of mocap position noise
  double position_noise_m = kPlantSchema.number("position_noise_m");
  double yaw_noise_rad = kPlantSchema.number("yaw_noise_rad");  // std. dev. of mocap yaw noise
  std::uint64_t noise_seed = kPlantSchema.integer("noise_seed");
  // Not from `plant.*`: the fake drone sets these from `sim.drone.*`.
  double hover_brake_per_s = 4.0;  // 1/s, how hard the drone's own hover (PCMD flag 0) brakes
  PlantLimits identified_limits;   // the limits `model` was identified at (paper plant)

  // Reads `<prefix>.type`, `<prefix>.rate_hz`, `<prefix>.model.*`, `<prefix>.attitude.*`, ...
  // (prefix "plant"). actuation_delay_s defaults to 0.1 s on the attitude plant.
  static PlantSettings from_config(const config::Config& config, const std::string& prefix);
  // The sensors of this plant: the paper's world has no mocap latency and exact navdata.
  SensorSettings sensors() const;
};

}  // namespace quadtrack::plant
