#include "quadtrack/plant/attitude_plant.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/plant/integration.hpp"

namespace quadtrack::plant {

AttitudePlant::AttitudePlant(const PlantSettings& settings, const State& initial)
    : settings_(settings),
      limits_(settings.identified_limits),
      actuation_(settings.actuation_delay_s, settings.input_lag_s, settings.rate_hz),
      sensors_(settings.sensors(), settings.rate_hz) {
  reset(initial);
}

void AttitudePlant::reset(const State& initial) {
  full_.setZero();
  time_ = 0.0;
  pending_dt_ = 0.0;
  actuation_.reset();
  applied_.setZero();
  set_state(initial);
  sensors_.reset(measure_truth());
}

Pose AttitudePlant::measure_truth() const { return {full_(kX), full_(kY), full_(kZ), full_(kPsi)}; }

void AttitudePlant::set_state(const State& x) {
  full_(kX) = x(model::kX);
  full_(kY) = x(model::kY);
  full_(kZ) = x(model::kZ);
  full_(kPsi) = x(model::kPsi);
  const double c = std::cos(x(model::kPsi)), s = std::sin(x(model::kPsi));
  full_(kVxW) = c * x(model::kVx) - s * x(model::kVy);
  full_(kVyW) = s * x(model::kVx) + c * x(model::kVy);
  sync_state();
}

void AttitudePlant::sync_state() {
  state_(model::kX) = full_(kX);
  state_(model::kY) = full_(kY);
  state_(model::kZ) = full_(kZ);
  state_(model::kPsi) = full_(kPsi);
  const double c = std::cos(full_(kPsi)), s = std::sin(full_(kPsi));
  state_(model::kVx) = c * full_(kVxW) + s * full_(kVyW);
  state_(model::kVy) = -s * full_(kVxW) + c * full_(kVyW);
}

void AttitudePlant::step(const Control& u, double dt) {
  advance({u.cwiseMax(-1.0).cwiseMin(1.0), false}, dt);
}

void AttitudePlant::hover(double dt) { advance({Control::Zero(), true}, dt); }

void AttitudePlant::advance(const Actuated& commanded, double dt) {
  if (!(dt > 0.0)) return;
  advance_in_steps(pending_dt_, dt, 1.0 / settings_.rate_hz,
                   [&](double h) { substep(commanded, h); });
}

AttitudePlant::Full AttitudePlant::derivative(const Full& s, const Actuated& a) const {
  const AttitudeCoefficients& k = settings_.attitude;
  const double c2 = k.c2 * settings_.velocity_gain_scale;
  const double c = std::cos(s(kPsi)), sn = std::sin(s(kPsi));
  double tilt_f_cmd = 0.0, tilt_l_cmd = 0.0, vz_cmd = 0.0, r_cmd = 0.0;
  if (a.hover) {
    // The drone's own velocity hold: the tilt that makes dv/dt = -brake v
    // (c1 (1 + c2 K) = brake), within its tilt limit; altitude and heading held.
    const double vx_V = c * s(kVxW) + sn * s(kVyW);
    const double vy_V = -sn * s(kVxW) + c * s(kVyW);
    const double gain = std::max(0.0, settings_.hover_brake_per_s / k.c1 - 1.0) / c2;
    const double f_max = std::sin(limits_.euler_angle_max);
    tilt_f_cmd = std::asin(std::clamp(-gain * vx_V, -f_max, f_max));
    tilt_l_cmd = std::asin(std::clamp(-gain * vy_V, -f_max, f_max));
  } else {
    tilt_f_cmd = a.u(model::kUf) * limits_.euler_angle_max;
    tilt_l_cmd = a.u(model::kUs) * limits_.euler_angle_max;
    vz_cmd = a.u(model::kUz) * limits_.control_vz_max;
    r_cmd = a.u(model::kUpsi) * limits_.control_yaw;
  }
  // The thrust direction's horizontal part: pitched forward by tilt_f, then
  // rolled left by tilt_l; vehicle frame, rotated by yaw into the world.
  const double f_f = std::sin(s(kTiltF)) * std::cos(s(kTiltL));
  const double f_l = std::sin(s(kTiltL));
  const double f_x = c * f_f - sn * f_l;
  const double f_y = sn * f_f + c * f_l;
  Full d;
  d(kX) = s(kVxW);
  d(kY) = s(kVyW);
  d(kZ) = s(kVz);
  d(kPsi) = s(kR);
  d(kVxW) = k.c1 * (c2 * f_x - (s(kVxW) - wind_x_));
  d(kVyW) = k.c1 * (c2 * f_y - (s(kVyW) - wind_y_));
  d(kVz) = k.c7 * (vz_cmd - s(kVz));
  d(kR) = k.c5 * (r_cmd - s(kR));
  d(kTiltF) = k.c3 * (tilt_f_cmd - s(kTiltF));
  d(kTiltL) = k.c3 * (tilt_l_cmd - s(kTiltL));
  return d;
}

void AttitudePlant::substep(const Actuated& commanded, double h) {
  const Actuated& a = actuation_.advance(commanded, h);
  full_ = rk4_step(full_, h, [&](const Full& s) { return derivative(s, a); });
  time_ += h;
  // What acts, normalised: hover reports the tilt it commands itself.
  applied_ = a.u;
  if (a.hover) {
    applied_.setZero();
    if (limits_.euler_angle_max > 0.0) {
      applied_(model::kUf) = full_(kTiltF) / limits_.euler_angle_max;
      applied_(model::kUs) = full_(kTiltL) / limits_.euler_angle_max;
    }
  }
  sync_state();
  sensors_.record(measure_truth());
}

Pose AttitudePlant::measure_pose() { return sensors_.pose(measure_truth()); }

NavdataReading AttitudePlant::measure_navdata() {
  NavdataReading r;
  r.tilt_forward_rad = full_(kTiltF);
  r.tilt_left_rad = full_(kTiltL);
  r.psi_rad = full_(kPsi);
  r.vx_m_s = state_(model::kVx);
  r.vy_m_s = state_(model::kVy);
  r.vz_m_s = full_(kVz);
  return sensors_.navdata(r);
}

}  // namespace quadtrack::plant
