// What a simulated vehicle's sensors report: the mocap pose (noise, and a
// latency: the pose of `mocap_latency_s` ago) and navdata (tilt, yaw and
// body-frame velocities with noise). Both plants sample their truth through it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

namespace quadtrack::plant {

struct Pose {
  double x = 0, y = 0, z = 0, psi = 0;
};

// Navdata's view, in the controller's frame: tilt_forward > 0 accelerates
// forward (nose down), tilt_left > 0 accelerates left; velocities in the
// vehicle frame (x forward, y left), vz up.
struct NavdataReading {
  double tilt_forward_rad = 0, tilt_left_rad = 0, psi_rad = 0;
  double vx_m_s = 0, vy_m_s = 0, vz_m_s = 0;
};

struct SensorSettings {
  double position_noise_m = 0;    // std. dev. of mocap position
  double yaw_noise_rad = 0;       // std. dev. of mocap yaw
  double mocap_latency_s = 0;     // the pose reported is this old
  double velocity_noise_m_s = 0;  // std. dev. of navdata velocities
  double angle_noise_rad = 0;     // std. dev. of navdata tilt and yaw
  std::uint64_t seed = 1;
};

class Sensors {
 public:
  // `record_rate_hz`: how often record() is called (the plant's rate), which
  // sizes the latency line.
  Sensors(const SensorSettings& settings, double record_rate_hz);

  void reset(const Pose& truth);
  // The true pose at one more integration step.
  void record(const Pose& truth);
  Pose pose(const Pose& truth_now);
  NavdataReading navdata(const NavdataReading& truth);

 private:
  double noise(double sigma);

  SensorSettings settings_;
  std::vector<Pose> history_;  // ring: the last latency's poses, oldest at head_
  std::size_t head_ = 0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace quadtrack::plant
