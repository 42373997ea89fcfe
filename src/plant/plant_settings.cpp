#include "quadtrack/plant/plant_settings.hpp"

#include "quadtrack/config/schema.hpp"
#include "quadtrack/model/flight_limits_schema.hpp"

namespace quadtrack::plant {

const char* to_string(PlantType type) {
  switch (type) {
    case PlantType::kPaper:
      return "paper";
    case PlantType::kAttitude:
      return "attitude";
  }
  return "?";
}

PlantLimits PlantLimits::from_config(const config::Config& config, const std::string& prefix) {
  const config::SchemaReader r(config, model::kFlightLimitsSchema, prefix);
  PlantLimits l;
  l.euler_angle_max = r.number("euler_angle_max");
  l.control_vz_max = r.number("control_vz_max");
  l.control_yaw = r.number("control_yaw");
  return l;
}

PlantSettings PlantSettings::from_config(const config::Config& config, const std::string& prefix) {
  const config::SchemaReader r(config, kPlantSchema, prefix);
  PlantSettings s;
  s.type = r.choice("type") == "attitude" ? PlantType::kAttitude : PlantType::kPaper;
  s.rate_hz = r.number("rate_hz");
  s.model = model::ModelParameters::from_config(config, prefix + ".model");
  s.attitude.c1 = r.number("attitude.c1");
  s.attitude.c2 = r.number("attitude.c2");
  s.attitude.c3 = r.number("attitude.c3");
  s.attitude.c5 = r.number("attitude.c5");
  s.attitude.c7 = r.number("attitude.c7");
  s.attitude.mocap_latency_s = r.number("attitude.mocap_latency_s");
  s.attitude.velocity_noise_m_s = r.number("attitude.velocity_noise_m_s");
  s.attitude.angle_noise_rad = r.number("attitude.angle_noise_rad");
  s.velocity_gain_scale = r.number("velocity_gain_scale");
  s.input_lag_s = r.number("input_lag_s");
  s.actuation_delay_s = s.type == PlantType::kAttitude
                            ? r.number_defaulting("actuation_delay_s", kAttitudeActuationDelayS)
                            : r.number("actuation_delay_s");
  s.position_noise_m = r.number("position_noise_m");
  s.yaw_noise_rad = r.number("yaw_noise_rad");
  s.noise_seed = static_cast<std::uint64_t>(r.integer("noise_seed"));
  return s;
}

SensorSettings PlantSettings::sensors() const {
  SensorSettings s;
  s.position_noise_m = position_noise_m;
  s.yaw_noise_rad = yaw_noise_rad;
  s.seed = noise_seed;
  if (type == PlantType::kAttitude) {
    s.mocap_latency_s = attitude.mocap_latency_s;
    s.velocity_noise_m_s = attitude.velocity_noise_m_s;
    s.angle_noise_rad = attitude.angle_noise_rad;
  }
  return s;
}

}  // namespace quadtrack::plant
