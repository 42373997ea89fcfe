#include "quadtrack/estimation/jump_gate.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/estimation/angle.hpp"
#include "quadtrack/estimation/estimator_schema.hpp"

namespace quadtrack::estimation {

JumpGateSettings JumpGateSettings::from_config(const config::Config& config,
                                               const std::string& prefix) {
  const config::SchemaReader r(config, kJumpGateSchema, prefix);
  JumpGateSettings s;
  s.enabled = r.flag("enabled");
  s.position_m = r.number("position_m");
  s.speed_mps = r.number("speed_mps");
  s.yaw_rad = r.number("yaw_rad");
  s.yaw_rate_rad_s = r.number("yaw_rate_rad_s");
  s.horizon_s = r.number("horizon_s");
  s.relocate_s = r.number("relocate_s");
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
