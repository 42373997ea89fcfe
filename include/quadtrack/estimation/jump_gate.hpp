// The mocap jump gate: a pose farther from the last accepted one than the
// vehicle can have moved since is refused. VRPN has no checksum, so a
// corrupted datagram that still decodes is a pose; this is where an absurd
// one stops, before it reaches the estimate (and before it counts as fresh).
//
// Reachable set: |p - p_last| <= position_m + speed_mps * dt and
// |psi - psi_last| <= yaw_rad + yaw_rate_rad_s * dt, dt the time since the
// last accepted pose, counted up to horizon_s. After a short gap the bound
// grows, so a pose after a brief blackout is taken wherever the vehicle could
// be by then; it stops growing at horizon_s, or a bound that grows for ever
// would in the end take any pose at all (a wrong body, steady garbage)
// without the consistency test below.
//
// Re-location: the mocap system may re-identify the body elsewhere, or the
// drone is carried faster than the bound. Refused poses that are consistent
// with each other (the same bound between successive ones) for relocate_s
// are taken as the truth: the gate (and the estimator) start again there. A
// pose consistent with the old track in between ends the candidate, so
// scattered corrupted poses never add up to one. relocate_s is longer than
// the supervisor's mocap stale time plus its grace period (0.15 + 1 s by
// default): in flight the refused poses leave the mocap stale, the failsafe
// hovers and then lands before the gate re-locates.
#pragma once

#include <cstdint>
#include <string>

#include "quadtrack/estimation/estimator_schema.hpp"
#include "quadtrack/estimation/measurement.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::estimation {

struct JumpGateSettings {
  bool enabled = kJumpGateSchema.flag("enabled");
  // allowed beyond the speed bound (noise, a tick's jitter), m
  double position_m = kJumpGateSchema.number("position_m");
  // the fastest the vehicle moves (AR.Drone 2.0 at 12 deg tilt)
  double speed_mps = kJumpGateSchema.number("speed_mps");
  double yaw_rad = kJumpGateSchema.number("yaw_rad");  // allowed beyond the yaw-rate bound, rad
  // the fastest it turns (the drone's limit: 350 deg/s)
  double yaw_rate_rad_s = kJumpGateSchema.number("yaw_rate_rad_s");
  // the speed terms count the time since the last accepted pose up to this
  double horizon_s = kJumpGateSchema.number("horizon_s");
  // consistent refused poses this long: start again there
  double relocate_s = kJumpGateSchema.number("relocate_s");

  // Reads `<prefix>.enabled`, `<prefix>.position_m`, ...; throws config::ConfigError.
  static JumpGateSettings from_config(const config::Config& config, const std::string& prefix);
};

enum class JumpVerdict : std::uint8_t {
  kAccept,    // within reach of the last accepted pose (or the first one)
  kReject,    // out of reach
  kRelocate,  // out of reach of the old track, but consistent for relocate_s: start here
};

class JumpGate {
 public:
  explicit JumpGate(const JumpGateSettings& settings = {}) : settings_(settings) {}

  // A finite pose newer than the last accepted one. Allocates nothing.
  JumpVerdict check(const PoseMeasurement& pose);
  void reset();
  const JumpGateSettings& settings() const { return settings_; }

 private:
  // Could the vehicle have gone from `from` to `to`?
  bool reachable(const PoseMeasurement& from, const PoseMeasurement& to) const;

  JumpGateSettings settings_;
  bool has_accepted_ = false;
  PoseMeasurement accepted_;
  bool has_candidate_ = false;  // refused poses consistent with each other
  double candidate_since_s_ = 0;
  PoseMeasurement candidate_;  // the latest of them
};

}  // namespace quadtrack::estimation
