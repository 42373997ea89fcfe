// The identification flight (mission.type identify): a short excitation of
// each axis in turn (x, y, z, yaw) through the position reference, so the
// NMPC stays in the loop and the geofence bounds the whole flight. Per axis:
// hold the start point, step +A, step to -A, step back, then a chirp
// (frequency sweeping up) whose amplitude shrinks with frequency so the
// reference never asks for more than a gentle acceleration (x, y) or rate
// (z, yaw), ending at the start point, where the next axis begins.
// Slot of one axis: start (hold_s), +A (hold_s), start, -A, start, chirp. The flight log
// of this mission is what tools/quadtrack-identify reads.
#pragma once

#include <string>

#include "quadtrack/control/follow/fence_box.hpp"
#include "quadtrack/control/mission_schema.hpp"
#include "quadtrack/control/reference/reference.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::control {

struct IdentifySettings {  // defaults and ranges: control/mission_schema.hpp
  // x, y, z (m), yaw (rad): the start and return point
  Target start{kIdentifySchema.list<3>("start")[0], kIdentifySchema.list<3>("start")[1],
               kIdentifySchema.list<3>("start")[2], kIdentifySchema.number("yaw_rad")};
  double step_m = kIdentifySchema.number("step_m");              // x and y step amplitude A
  double step_z_m = kIdentifySchema.number("step_z_m");          // z step amplitude
  double step_yaw_rad = kIdentifySchema.number("step_yaw_rad");  // yaw step amplitude
  // each step is held this long (and the start point between)
  double hold_s = kIdentifySchema.number("hold_s");
  double chirp_s = kIdentifySchema.number("chirp_s");  // chirp length per axis
  double chirp_start_hz = kIdentifySchema.list<2>("chirp_hz")[0];
  double chirp_end_hz = kIdentifySchema.list<2>("chirp_hz")[1];
  // x, y chirp amplitude: at most this peak acceleration
  double chirp_accel_mps2 = kIdentifySchema.number("chirp_accel_mps2");
  FenceBox fence;  // the geofence (geofence.*)
  // the reference stays this far inside the fence
  double fence_margin_m = kIdentifySchema.number("fence_margin_m");

  // Reads `<prefix>.*` (e.g. "mission.identify") and the top-level
  // `geofence.*`. `validate_fence`: the flight (start +- the step amplitudes)
  // must lie fence_margin_m inside the geofence; else ConfigError naming the key.
  static IdentifySettings from_config(const config::Config& config, const std::string& prefix,
                                      bool validate_fence);

  // Length of one axis' excitation and of the whole flight (ends at the start point).
  double axis_duration_s() const { return 5.0 * hold_s + chirp_s; }
  double duration_s() const { return 4.0 * axis_duration_s() + hold_s; }
};

class IdentifyReference final : public Reference {
 public:
  explicit IdentifyReference(const IdentifySettings& settings) : s_(settings) {}

  ReferenceSample sample(double t) const override;
  const char* name() const override { return "identify"; }
  bool known_in_advance() const override { return true; }

  const IdentifySettings& settings() const { return s_; }

 private:
  // The excursion from the start point of the axis being excited, at time
  // tau into that axis' slot, and its segment within the slot.
  double offset(int axis, double tau, int& segment) const;

  IdentifySettings s_;
};

}  // namespace quadtrack::control
