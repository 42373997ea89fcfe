#include "quadtrack/plant/plant_settings.hpp"

#include "quadtrack/config/config.hpp"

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
  const PlantLimits d;
  PlantLimits l;
  l.euler_angle_max = config.get_double(prefix + ".euler_angle_max", d.euler_angle_max, 0.0, 0.52);
  l.control_vz_max = config.get_double(prefix + ".control_vz_max", d.control_vz_max, 0.2, 2.0);
  l.control_yaw = config.get_double(prefix + ".control_yaw", d.control_yaw, 0.7, 6.11);
  return l;
}

PlantSettings PlantSettings::from_config(const config::Config& config, const std::string& prefix) {
  const PlantSettings d;
  PlantSettings s;
  const std::string type =
      config.get_enum(prefix + ".type", to_string(d.type), {"paper", "attitude"});
  s.type = type == "attitude" ? PlantType::kAttitude : PlantType::kPaper;
  s.rate_hz = config.get_double(prefix + ".rate_hz", d.rate_hz, 10, 100000);
  s.model = model::ModelParameters::from_config(config, prefix + ".model");
  const std::string a = prefix + ".attitude.";
  const AttitudeCoefficients da;
  s.attitude.c1 = config.get_double(a + "c1", da.c1, 0.01, 100);
  s.attitude.c2 = config.get_double(a + "c2", da.c2, 0.01, 1000);
  s.attitude.c3 = config.get_double(a + "c3", da.c3, 0.1, 1000);
  s.attitude.c5 = config.get_double(a + "c5", da.c5, 0.1, 1000);
  s.attitude.c7 = config.get_double(a + "c7", da.c7, 0.1, 1000);
  s.attitude.mocap_latency_s = config.get_double(a + "mocap_latency_s", da.mocap_latency_s, 0, 1);
  s.attitude.velocity_noise_m_s =
      config.get_double(a + "velocity_noise_m_s", da.velocity_noise_m_s, 0, 1);
  s.attitude.angle_noise_rad = config.get_double(a + "angle_noise_rad", da.angle_noise_rad, 0, 0.5);
  s.velocity_gain_scale =
      config.get_double(prefix + ".velocity_gain_scale", d.velocity_gain_scale, 0.01, 100);
  s.input_lag_s = config.get_double(prefix + ".input_lag_s", d.input_lag_s, 0, 10);
  // tum_ardrone's filter assumes 100 ms from command to effect on the real drone.
  const double delay_default = s.type == PlantType::kAttitude ? 0.1 : d.actuation_delay_s;
  s.actuation_delay_s = config.get_double(prefix + ".actuation_delay_s", delay_default, 0, 2);
  s.position_noise_m = config.get_double(prefix + ".position_noise_m", d.position_noise_m, 0, 1);
  s.yaw_noise_rad = config.get_double(prefix + ".yaw_noise_rad", d.yaw_noise_rad, 0, 1);
  s.noise_seed = static_cast<std::uint64_t>(
      config.get_int(prefix + ".noise_seed", static_cast<int>(d.noise_seed), 0, 1 << 30));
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
