#include "quadtrack/ardrone/pcmd_mapping.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::ardrone {
namespace detail {
namespace {
// + 0.0f turns -0.0 into +0.0, so a zero axis is sent as 0, not -2147483648.
float clamp_unit(double v) { return static_cast<float>(std::clamp(v, -1.0, 1.0)) + 0.0f; }
double clamp_unit_or_zero(float v) {
  return std::isfinite(v) ? std::clamp(static_cast<double>(v), -1.0, 1.0) : 0.0;
}
}  // namespace
}  // namespace detail

// Signs: see the header. pitch = -u_f, roll = -u_s, gaz = u_z, yaw = -u_psi.
Pcmd pcmd_from_control(const model::Control& u) {
  if (!u.allFinite()) return Pcmd::hover();
  Pcmd p;
  p.flags = pcmd_flags::kProgressive;
  p.roll = detail::clamp_unit(-u[model::kUs]);   // u_s > 0 is left; roll > 0 is right
  p.pitch = detail::clamp_unit(-u[model::kUf]);  // u_f > 0 is forward; pitch < 0 is forward
  p.gaz = detail::clamp_unit(u[model::kUz]);     // both up
  p.yaw = detail::clamp_unit(-u[model::kUpsi]);  // u_psi > 0 is CCW; yaw > 0 is CW
  return p;
}

model::Control control_from_pcmd(const Pcmd& pcmd) {
  model::Control u;
  u[model::kUf] = -detail::clamp_unit_or_zero(pcmd.pitch);
  u[model::kUs] = -detail::clamp_unit_or_zero(pcmd.roll);
  u[model::kUz] = detail::clamp_unit_or_zero(pcmd.gaz);
  u[model::kUpsi] = -detail::clamp_unit_or_zero(pcmd.yaw);
  return u;
}

}  // namespace quadtrack::ardrone
