#include "quadtrack/model/quadrotor_model.hpp"

#include <cmath>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::model {

ModelParameters ModelParameters::from_config(const config::Config& config,
                                             const std::string& prefix) {
  const config::SchemaReader r(config, kModelSchema, prefix);
  ModelParameters p;
  p.velocity_damping = r.number("velocity_damping");
  p.velocity_gain = r.number("velocity_gain");
  p.climb_gain = r.number("climb_gain");
  p.yaw_rate_gain = r.number("yaw_rate_gain");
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
