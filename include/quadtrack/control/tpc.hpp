// Target position control, the paper's eq. (15), per channel c in {x, y, z, yaw}:
//   x_des,c = w_c + K_P,c e_c + K_I,c I_c,   e = w - x,
// where I is `continuous` (integral of e dt, K_I in 1/s) or `per_sample` (a sum
// of e per control tick, K_I per tick). The shift x_des - w is clamped per
// channel; the integrator is frozen while its channel is clamped, and reset
// when the mission segment changes or the vehicle is not flying.
//
// Beyond the paper, an along-track integral (along_track_ki): the error's
// component along the reference's horizontal direction of motion, integrated
// and applied along the present direction of motion. It is kept across
// segments: a drone slower (or faster) than the model lags (or leads) by the
// same amount along every edge of a path, which the per-channel integrals
// must learn again after each corner.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "quadtrack/control/reference.hpp"
#include "quadtrack/control/tpc_schema.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::control {

enum class IntegralForm : std::uint8_t { kContinuous, kPerSample };
const char* to_string(IntegralForm form);

struct TpcGains {
  double kp = 0;  // 1
  double ki = 0;  // 1/s (continuous) or 1/tick (per_sample)
};

// The verdict of one update.
enum class TpcResult : std::uint8_t {
  kOk,        // x_des = w + shift, every channel inside its limit
  kClamped,   // at least one channel at its shift limit (clamped_mask says which)
  kInactive,  // not flying or TPC disabled: x_des = w, integrator reset or held at 0
};
const char* to_string(TpcResult result);

struct TpcSettings {
  // Defaults and ranges: control/tpc_schema.hpp.
  bool enabled = kTpcSchema.flag("enabled");
  IntegralForm integral = kTpcSchema.choice("integral") == "continuous"
                              ? IntegralForm::kContinuous
                              : IntegralForm::kPerSample;
  // x, y, z, yaw.
  std::array<TpcGains, 4> gains{{{kTpcSchema.number("x.kp"), kTpcSchema.number("x.ki")},
                                 {kTpcSchema.number("y.kp"), kTpcSchema.number("y.ki")},
                                 {kTpcSchema.number("z.kp"), kTpcSchema.number("z.ki")},
                                 {kTpcSchema.number("yaw.kp"), kTpcSchema.number("yaw.ki")}}};
  double max_shift_m = kTpcSchema.number("max_shift_m");  // per position channel, and along-track
  double max_shift_rad = kTpcSchema.number("max_shift_rad");    // yaw channel
  double along_track_ki = kTpcSchema.number("along_track_ki");  // 1/s or 1/tick; 0: off

  // Reads the keys of kTpcSchema below `prefix`.
  static TpcSettings from_config(const config::Config& config,
                                 const std::string& prefix = "control.tpc");
};

struct TpcInput {
  ReferenceSample reference;
  Target x = Target::Zero();  // measured [x, y, z, psi]
  double dt = 0.01;           // s since the last update
  bool active = true;         // flying under this controller; false resets the integrator
};

struct TpcOutput {
  Target x_des = Target::Zero();  // the target handed to the NMPC (psi on the branch of x's yaw)
  Target error = Target::Zero();  // e = w - x (yaw wrapped)
  Target shift = Target::Zero();  // x_des - w
  Target integral = Target::Zero();
  double along_track_integral = 0;  // of the along-track error (m s, or m per tick)
  std::uint8_t clamped_mask = 0;    // bit c set: channel c at its shift limit
  bool reset = false;               // the integrator was reset this update
};

class TargetPositionControl {
 public:
  explicit TargetPositionControl(const TpcSettings& settings = {});
  TpcResult update(const TpcInput& input, TpcOutput& output);
  void reset();
  const TpcSettings& settings() const { return settings_; }

 private:
  TpcSettings settings_;
  Target integral_ = Target::Zero();
  double along_ = 0;  // along-track integral, kept across segments
  int segment_ = 0;
  bool have_segment_ = false;
};

}  // namespace quadtrack::control
