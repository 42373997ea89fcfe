#include "quadtrack/estimation/jump_gate.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/config/config.hpp"
#include "quadtrack/estimation/angle.hpp"

namespace quadtrack::estimation {

JumpGateSettings JumpGateSettings::from_config(const config::Config& config,
                                               const std::string& prefix) {
  const JumpGateSettings d;
  JumpGateSettings s;
  s.enabled = config.get_bool(prefix + ".enabled", d.enabled);
  s.position_m = config.get_double(prefix + ".position_m", d.position_m, 0.001, 100);
  s.speed_mps = config.get_double(prefix + ".speed_mps", d.speed_mps, 0.1, 100);
  s.yaw_rad = config.get_double(prefix + ".yaw_rad", d.yaw_rad, 0.001, 3.2);
  s.yaw_rate_rad_s = config.get_double(prefix + ".yaw_rate_rad_s", d.yaw_rate_rad_s, 0.1, 100);
  s.horizon_s = config.get_double(prefix + ".horizon_s", d.horizon_s, 0.001, 60);
  s.relocate_s = config.get_double(prefix + ".relocate_s", d.relocate_s, 0.01, 60);
  return s;
}

bool JumpGate::reachable(const PoseMeasurement& from, const PoseMeasurement& to) const {
  const double dt = std::clamp(to.t_s - from.t_s, 0.0, settings_.horizon_s);
  const double dx = to.x - from.x, dy = to.y - from.y, dz = to.z - from.z;
  const double distance = std::sqrt(dx * dx + dy * dy + dz * dz);
  const double turn = std::abs(wrap_angle(to.psi - from.psi));
  // Written so that a NaN anywhere is out of reach.
  return distance <= settings_.position_m + settings_.speed_mps * dt &&
         turn <= settings_.yaw_rad + settings_.yaw_rate_rad_s * dt;
}

JumpVerdict JumpGate::check(const PoseMeasurement& pose) {
  if (!settings_.enabled || !has_accepted_ || reachable(accepted_, pose)) {
    has_accepted_ = true;
    accepted_ = pose;
    has_candidate_ = false;
    return JumpVerdict::kAccept;
  }
  if (has_candidate_ && reachable(candidate_, pose)) {
    candidate_ = pose;
    if (pose.t_s - candidate_since_s_ >= settings_.relocate_s) {
      accepted_ = pose;
      has_candidate_ = false;
      return JumpVerdict::kRelocate;
    }
    return JumpVerdict::kReject;
  }
  has_candidate_ = true;
  candidate_since_s_ = pose.t_s;
  candidate_ = pose;
  return JumpVerdict::kReject;
}

void JumpGate::reset() {
  has_accepted_ = false;
  has_candidate_ = false;
}

}  // namespace quadtrack::estimation
