#include "quadtrack/model/quadrotor_model.hpp"

#include <cmath>

#include "quadtrack/config/config.hpp"

namespace quadtrack::model {

ModelParameters ModelParameters::from_config(const config::Config& config,
                                             const std::string& prefix) {
  const ModelParameters d;
  ModelParameters p;
  p.velocity_damping = config.get_double(prefix + ".velocity_damping", d.velocity_damping, -50, 0);
  p.velocity_gain = config.get_double(prefix + ".velocity_gain", d.velocity_gain, 1e-3, 100);
  p.climb_gain = config.get_double(prefix + ".climb_gain", d.climb_gain, 1e-3, 100);
  p.yaw_rate_gain = config.get_double(prefix + ".yaw_rate_gain", d.yaw_rate_gain, 1e-3, 100);
  return p;
}

StateJacobian QuadrotorModel::state_jacobian(const State& x) const {
  StateJacobian a = StateJacobian::Zero();
  const double c = std::cos(x(kPsi));
  const double s = std::sin(x(kPsi));
  a(kX, kPsi) = -x(kVx) * s - x(kVy) * c;
  a(kX, kVx) = c;
  a(kX, kVy) = -s;
  a(kY, kPsi) = x(kVx) * c - x(kVy) * s;
  a(kY, kVx) = s;
  a(kY, kVy) = c;
  a(kVx, kVx) = p_.velocity_damping;
  a(kVy, kVy) = p_.velocity_damping;
  return a;
}

ControlJacobian QuadrotorModel::control_jacobian() const {
  ControlJacobian b = ControlJacobian::Zero();
  b(kZ, kUz) = p_.climb_gain;
  b(kPsi, kUpsi) = p_.yaw_rate_gain;
  b(kVx, kUf) = p_.velocity_gain;
  b(kVy, kUs) = p_.velocity_gain;
  return b;
}

}  // namespace quadtrack::model
