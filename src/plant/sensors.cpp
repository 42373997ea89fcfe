#include "quadtrack/plant/sensors.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::plant {

Sensors::Sensors(const SensorSettings& settings, double record_rate_hz)
    : settings_(settings), rng_(settings.seed) {
  // The newest entry is the pose now, the oldest (at head_) that of `steps` records ago.
  const auto steps =
      static_cast<std::size_t>(std::lround(settings.mocap_latency_s * record_rate_hz));
  history_.assign(steps > 0 ? steps + 1 : 0, Pose{});
}

void Sensors::reset(const Pose& truth) {
  std::fill(history_.begin(), history_.end(), truth);
  head_ = 0;
}

void Sensors::record(const Pose& truth) {
  if (history_.empty()) return;
  history_[head_] = truth;
  head_ = (head_ + 1) % history_.size();
}

double Sensors::noise(double sigma) { return sigma > 0.0 ? sigma * normal_(rng_) : 0.0; }

Pose Sensors::pose(const Pose& truth_now) {
  // The oldest entry of the ring is the pose of one latency ago.
  Pose pose = history_.empty() ? truth_now : history_[head_];
  if (settings_.position_noise_m > 0.0) {
    pose.x += noise(settings_.position_noise_m);
    pose.y += noise(settings_.position_noise_m);
    pose.z += noise(settings_.position_noise_m);
  }
  pose.psi += noise(settings_.yaw_noise_rad);
  return pose;
}

NavdataReading Sensors::navdata(const NavdataReading& truth) {
  NavdataReading r = truth;
  if (settings_.angle_noise_rad > 0.0) {
    r.tilt_forward_rad += noise(settings_.angle_noise_rad);
    r.tilt_left_rad += noise(settings_.angle_noise_rad);
    r.psi_rad += noise(settings_.angle_noise_rad);
  }
  if (settings_.velocity_noise_m_s > 0.0) {
    r.vx_m_s += noise(settings_.velocity_noise_m_s);
    r.vy_m_s += noise(settings_.velocity_noise_m_s);
    r.vz_m_s += noise(settings_.velocity_noise_m_s);
  }
  return r;
}

}  // namespace quadtrack::plant
