#include "quadtrack/plant/plant.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/plant/integration.hpp"

namespace quadtrack::plant {
namespace {

// The coefficients flown: the gain scale, and the drone's limits against those
// the model was identified at (a larger euler_angle_max tilts further per PCMD).
model::ModelParameters flown(const PlantSettings& s, const PlantLimits& limits) {
  model::ModelParameters p = s.model;
  p.velocity_gain *=
      s.velocity_gain_scale * limits.euler_angle_max / s.identified_limits.euler_angle_max;
  p.climb_gain *= limits.control_vz_max / s.identified_limits.control_vz_max;
  p.yaw_rate_gain *= limits.control_yaw / s.identified_limits.control_yaw;
  return p;
}

}  // namespace

Plant::Plant(const PlantSettings& settings, const State& initial)
    : settings_(settings),
      limits_(settings.identified_limits),
      model_(flown(settings, limits_)),
      state_(initial),
      actuation_(settings.actuation_delay_s, settings.input_lag_s, settings.rate_hz),
      sensors_(settings.sensors(), settings.rate_hz) {}

void Plant::reset(const State& initial) {
  state_ = initial;
  actuation_.reset();
  time_ = 0.0;
  pending_dt_ = 0.0;
}

void Plant::set_limits(const PlantLimits& limits) {
  limits_ = limits;
  model_ = model::QuadrotorModel(flown(settings_, limits_));
}

void Plant::step(const Control& u, double dt) {
  if (!(dt > 0.0)) return;
  const Control commanded = u.cwiseMax(-1.0).cwiseMin(1.0);
  advance_in_steps(pending_dt_, dt, 1.0 / settings_.rate_hz,
                   [&](double h) { substep(commanded, h); });
}

void Plant::hover(double dt) {
  const double gain = model_.parameters().velocity_gain;
  const double k = settings_.hover_brake_per_s;
  Control u = Control::Zero();
  u(model::kUf) = std::clamp(-k * state_(model::kVx) / gain, -1.0, 1.0);
  u(model::kUs) = std::clamp(-k * state_(model::kVy) / gain, -1.0, 1.0);
  step(u, dt);
}

State Plant::derivative(const State& x, const Control& u) const {
  State dx = model_.dynamics(x, u);
  if (wind_x_ != 0.0 || wind_y_ != 0.0) {
    // damping * (v - wind), the wind rotated into the vehicle frame.
    const double c = std::cos(x(model::kPsi)), s = std::sin(x(model::kPsi));
    const double damping = model_.parameters().velocity_damping;
    dx(model::kVx) -= damping * (c * wind_x_ + s * wind_y_);
    dx(model::kVy) -= damping * (-s * wind_x_ + c * wind_y_);
  }
  return dx;
}

void Plant::substep(const Control& commanded, double h) {
  const Control& applied = actuation_.advance({commanded, false}, h).u;
  state_ = rk4_step(state_, h, [&](const State& x) { return derivative(x, applied); });
  time_ += h;
}

Pose Plant::measure_pose() {
  return sensors_.pose(
      {state_(model::kX), state_(model::kY), state_(model::kZ), state_(model::kPsi)});
}

NavdataReading Plant::measure_navdata() {
  const Control& a = actuation_.acting().u;
  NavdataReading r;
  r.tilt_forward_rad = a(model::kUf) * limits_.euler_angle_max;
  r.tilt_left_rad = a(model::kUs) * limits_.euler_angle_max;
  r.psi_rad = state_(model::kPsi);
  r.vx_m_s = state_(model::kVx);
  r.vy_m_s = state_(model::kVy);
  r.vz_m_s = model_.parameters().climb_gain * a(model::kUz);
  return sensors_.navdata(r);
}

}  // namespace quadtrack::plant
