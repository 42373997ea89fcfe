#include "quadtrack/control/tpc.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/config/config.hpp"
#include "quadtrack/estimation/angle.hpp"

namespace quadtrack::control {

const char* to_string(IntegralForm form) {
  return form == IntegralForm::kContinuous ? "continuous" : "per_sample";
}

const char* to_string(TpcResult result) {
  switch (result) {
    case TpcResult::kOk:
      return "ok";
    case TpcResult::kClamped:
      return "clamped";
    case TpcResult::kInactive:
      return "inactive";
  }
  return "?";
}

TpcSettings TpcSettings::from_config(const config::Config& c, const std::string& prefix) {
  const config::SchemaReader r(c, kTpcSchema, prefix);
  TpcSettings s;
  s.enabled = r.flag("enabled");
  s.integral =
      r.choice("integral") == "continuous" ? IntegralForm::kContinuous : IntegralForm::kPerSample;
  static constexpr const char* kChannels[4] = {"x", "y", "z", "yaw"};
  for (std::size_t i = 0; i < 4; ++i) {
    const std::string channel = kChannels[i];
    s.gains[i].kp = r.number(channel + ".kp");
    s.gains[i].ki = r.number(channel + ".ki");
  }
  s.max_shift_m = r.number("max_shift_m");
  s.max_shift_rad = r.number("max_shift_rad");
  s.along_track_ki = r.number("along_track_ki");
  return s;
}

TargetPositionControl::TargetPositionControl(const TpcSettings& settings) : settings_(settings) {}

void TargetPositionControl::reset() {
  integral_.setZero();
  along_ = 0.0;
  have_segment_ = false;
}

TpcResult TargetPositionControl::update(const TpcInput& in, TpcOutput& out) {
  const Target& w = in.reference.w;
  out.error = w - in.x;
  out.error(3) = estimation::wrap_angle(out.error(3));
  out.reset = false;
  if (!in.active || !have_segment_ || in.reference.segment != segment_) {
    integral_.setZero();
    out.reset = true;
  }
  if (!in.active) along_ = 0.0;
  segment_ = in.reference.segment;
  have_segment_ = in.active;
  out.clamped_mask = 0;
  out.shift.setZero();

  if (settings_.enabled && in.active) {
    const double weight = settings_.integral == IntegralForm::kContinuous ? in.dt : 1.0;
    for (int i = 0; i < 4; ++i) {
      const TpcGains& g = settings_.gains[static_cast<std::size_t>(i)];
      const double limit = i == 3 ? settings_.max_shift_rad : settings_.max_shift_m;
      const double candidate = integral_(i) + weight * out.error(i);
      const double shift = g.kp * out.error(i) + g.ki * candidate;
      if (std::abs(shift) <= limit) {
        integral_(i) = candidate;
        out.shift(i) = shift;
      } else {
        // Saturated: keep the integrator where it was (anti-windup).
        out.shift(i) = std::clamp(g.kp * out.error(i) + g.ki * integral_(i), -limit, limit);
        out.clamped_mask |= static_cast<std::uint8_t>(1u << i);
      }
    }
  }
  const double speed = std::hypot(in.reference.w_dot(0), in.reference.w_dot(1));
  constexpr double kMovingMps = 1e-3;  // slower: no direction to speak of; the integral holds
  if (settings_.enabled && in.active && settings_.along_track_ki > 0.0 && speed > kMovingMps) {
    const double weight = settings_.integral == IntegralForm::kContinuous ? in.dt : 1.0;
    const double tx = in.reference.w_dot(0) / speed, ty = in.reference.w_dot(1) / speed;
    const double candidate = along_ + weight * (tx * out.error(0) + ty * out.error(1));
    const double limit = settings_.max_shift_m;
    if (std::abs(settings_.along_track_ki * candidate) <= limit) along_ = candidate;  // anti-windup
    const double shift = std::clamp(settings_.along_track_ki * along_, -limit, limit);
    out.shift(0) += shift * tx;
    out.shift(1) += shift * ty;
  }
  out.along_track_integral = along_;
  out.integral = integral_;
  out.x_des = w + out.shift;
  // Yaw target on the branch of the measured yaw, so the NMPC turns the short way.
  out.x_des(3) = in.x(3) + out.error(3) + out.shift(3);
  if (!settings_.enabled || !in.active) return TpcResult::kInactive;
  return out.clamped_mask != 0 ? TpcResult::kClamped : TpcResult::kOk;
}

}  // namespace quadtrack::control
