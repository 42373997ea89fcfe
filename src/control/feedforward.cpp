#include "quadtrack/control/feedforward.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::control {

void apply_feedforward(const Feedforward& ff, const Target& w_dot, double psi_rad,
                       const model::ModelParameters& m, model::State& x_des,
                       model::Control& u_ref) {
  if (!ff.velocity && !ff.input) return;
  // The reference's world velocity in the vehicle frame, v_V = R(-psi) dw/dt.
  const double c = std::cos(psi_rad);
  const double s = std::sin(psi_rad);
  const double vx_V = c * w_dot(0) + s * w_dot(1);
  const double vy_V = -s * w_dot(0) + c * w_dot(1);
  if (ff.velocity) {
    x_des(model::kVx) = vx_V;
    x_des(model::kVy) = vy_V;
  }
  if (ff.input) {
    // Eq. (3) at steady state: 0 = damping v + gain u, zdot = climb u_z, psidot = yaw u_psi.
    const auto bounded = [](double u) { return std::clamp(u, -1.0, 1.0); };
    u_ref(model::kUf) = bounded(-m.velocity_damping * vx_V / m.velocity_gain);
    u_ref(model::kUs) = bounded(-m.velocity_damping * vy_V / m.velocity_gain);
    u_ref(model::kUz) = bounded(w_dot(2) / m.climb_gain);
    u_ref(model::kUpsi) = bounded(w_dot(3) / m.yaw_rate_gain);
  }
}

}  // namespace quadtrack::control
