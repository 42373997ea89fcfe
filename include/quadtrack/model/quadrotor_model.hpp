// The paper's prediction model, eq. (3): a quadrotor with velocity-level inputs.
//
// State x = [x, y, z, psi, vx_V, vy_V] (world position, yaw, vehicle-frame
// velocity); control u = [u_f, u_s, u_z, u_psi], each normalised to [-1, 1].
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <string>

#include "quadtrack/model/model_schema.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::model {

inline constexpr int kStateDim = 6;
inline constexpr int kControlDim = 4;

using State = Eigen::Matrix<double, kStateDim, 1>;
using Control = Eigen::Matrix<double, kControlDim, 1>;
using StateJacobian = Eigen::Matrix<double, kStateDim, kStateDim>;
using ControlJacobian = Eigen::Matrix<double, kStateDim, kControlDim>;

enum StateIndex : int { kX = 0, kY = 1, kZ = 2, kPsi = 3, kVx = 4, kVy = 5 };
enum ControlIndex : int { kUf = 0, kUs = 1, kUz = 2, kUpsi = 3 };

struct ModelParameters {
  // Defaults and ranges: model/model_schema.hpp.
  double velocity_damping = kModelSchema.number("velocity_damping");  // 1/s, d(v_V)/dt per v_V
  double velocity_gain = kModelSchema.number("velocity_gain");        // m/s^2 per unit u_f / u_s
  double climb_gain = kModelSchema.number("climb_gain");              // m/s per unit u_z
  double yaw_rate_gain = kModelSchema.number("yaw_rate_gain");        // rad/s per unit u_psi

  // Reads `<prefix>.velocity_damping` etc.; throws ConfigError on bad values.
  static ModelParameters from_config(const config::Config& config, const std::string& prefix);
};

class QuadrotorModel {
 public:
  QuadrotorModel() = default;
  explicit QuadrotorModel(const ModelParameters& parameters) : p_(parameters) {}

  const ModelParameters& parameters() const { return p_; }

  // dx/dt = f(x, u).
  template <typename DerivedX, typename DerivedU>
  State dynamics(const Eigen::MatrixBase<DerivedX>& x, const Eigen::MatrixBase<DerivedU>& u) const {
    State dx;
    const double c = std::cos(x(kPsi));
    const double s = std::sin(x(kPsi));
    dx(kX) = x(kVx) * c - x(kVy) * s;
    dx(kY) = x(kVx) * s + x(kVy) * c;
    dx(kZ) = p_.climb_gain * u(kUz);
    dx(kPsi) = p_.yaw_rate_gain * u(kUpsi);
    dx(kVx) = p_.velocity_damping * x(kVx) + p_.velocity_gain * u(kUf);
    dx(kVy) = p_.velocity_damping * x(kVy) + p_.velocity_gain * u(kUs);
    return dx;
  }

  // df/dx; only the rows of x and y depend on the state (through psi).
  StateJacobian state_jacobian(const State& x) const;
  // df/du; constant for this model.
  ControlJacobian control_jacobian() const;

 private:
  ModelParameters p_;
};

}  // namespace quadtrack::model
