#include "quadtrack/control/controller.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/config/config.hpp"

namespace quadtrack::control {

using model::kPsi;
using model::kVx;
using model::kVy;

const char* to_string(ControlMode mode) {
  switch (mode) {
    case ControlMode::kIdle:
      return "idle";
    case ControlMode::kMission:
      return "mission";
    case ControlMode::kHold:
      return "hold";
    case ControlMode::kHover:
      return "hover";
  }
  return "?";
}

const char* to_string(ControlResult result) {
  switch (result) {
    case ControlResult::kOk:
      return "ok";
    case ControlResult::kIdle:
      return "idle";
    case ControlResult::kEstimateFault:
      return "estimate_fault";
    case ControlResult::kSolverFault:
      return "solver_fault";
    case ControlResult::kSolverNotConverged:
      return "solver_not_converged";
  }
  return "?";
}

ControllerSettings ControllerSettings::from_config(const config::Config& c,
                                                   const std::string& prefix) {
  ControllerSettings s;  // starts at the defaults
  s.rate_hz = c.get_double(prefix + ".rate_hz", s.rate_hz, 1, 1000);
  s.feedforward_velocity =
      c.get_bool(prefix + ".nmpc.feedforward_velocity", s.feedforward_velocity);
  s.feedforward_input = c.get_bool(prefix + ".nmpc.feedforward_input", s.feedforward_input);
  s.feedforward_target_motion =
      c.get_bool(prefix + ".nmpc.feedforward_target_motion", s.feedforward_target_motion);
  s.estimator = estimation::EstimatorSettings::from_config(c, prefix + ".estimator");
  s.tpc = TpcSettings::from_config(c, prefix + ".tpc");
  s.nmpc = NmpcSettings::from_config(c, prefix + ".nmpc");
  return s;
}

Controller::Controller(const ControllerSettings& settings, std::unique_ptr<Reference> mission)
    : settings_(settings),
      mission_(std::move(mission)),
      estimator_(settings.estimator),
      tpc_(settings.tpc),
      solver_(settings.nmpc) {}

void Controller::reset() {
  estimator_.reset();
  tpc_.reset();
  solver_.reset();
  solver_fault_latched_ = false;
  has_last_t_ = false;
  last_u_.setZero();
}

ControlResult Controller::update(const ControllerInput& in, ControllerOutput& out) {
  const double t = in.t_s;
  out = ControllerOutput{};
  out.tick = tick_++;
  out.t = t;
  out.mission_t = t - mission_t0_;
  // dt of this tick: the nominal period first, then the measured one (bounded,
  // so a stalled caller does not make one huge integration step).
  const double nominal_dt = 1.0 / settings_.rate_hz;
  const double dt = has_last_t_ ? std::clamp(t - last_t_, 0.0, 10.0 * nominal_dt) : nominal_dt;
  has_last_t_ = true;
  last_t_ = t;

  estimation::EstimatorInput estimator_in;
  estimator_in.t_s = t;
  estimator_in.has_pose = in.has_pose;
  estimator_in.pose = in.pose;
  estimator_in.has_velocity = in.has_velocity;
  estimator_in.velocity = in.velocity;
  estimator_in.u = last_u_;  // the command sent after the previous tick
  estimation::Estimate estimate;
  out.estimate_status = estimator_.update(estimator_in, estimate);
  out.pose_age_s = estimate.pose_age_s;
  out.x = estimate.x;

  if (in.hold) {
    out.reference = ReferenceSample{};
    out.reference.w = in.hold_target;
    out.reference.segment = -1;  // its own segment: entering hold resets the integrator
  } else {
    out.reference = mission_->sample(out.mission_t);
  }
  const Target position = out.x.head<4>();
  out.d_m = (out.reference.w.head<3>() - position.head<3>()).norm();

  const bool estimate_ok = out.estimate_status == estimation::EstimateStatus::kOk;
  const bool active = in.flying && estimate_ok;
  tpc_.update({out.reference, position, dt, active}, out.tpc);
  if (!in.flying || !estimate_ok) {
    out.mode = in.flying ? ControlMode::kHover : ControlMode::kIdle;
    out.result = in.flying ? ControlResult::kEstimateFault : ControlResult::kIdle;
    out.x_des.head<4>() = out.tpc.x_des;
    solver_.reset();  // restart cold from the state we next trust
    last_u_.setZero();
    return out.result;
  }

  NmpcInput nmpc_in;
  nmpc_in.x = out.x;
  nmpc_in.x_des.head<4>() = out.tpc.x_des;
  if (settings_.feedforward_velocity || settings_.feedforward_input) {
    // The reference's world velocity in the vehicle frame, v_V = R(-psi) dw/dt.
    const double c = std::cos(out.x(kPsi));
    const double s = std::sin(out.x(kPsi));
    const double vx_W = out.reference.w_dot(0);
    const double vy_W = out.reference.w_dot(1);
    const double vx_V = c * vx_W + s * vy_W;
    const double vy_V = -s * vx_W + c * vy_W;
    if (settings_.feedforward_velocity) {
      nmpc_in.x_des(kVx) = vx_V;
      nmpc_in.x_des(kVy) = vy_V;
    }
    if (settings_.feedforward_input) {
      // Eq. (3) at steady state: 0 = damping v + gain u, zdot = climb u_z, psidot = yaw u_psi.
      const model::ModelParameters& m = settings_.nmpc.model;
      const auto bounded = [](double u) { return std::clamp(u, -1.0, 1.0); };
      nmpc_in.u_ref(model::kUf) = bounded(-m.velocity_damping * vx_V / m.velocity_gain);
      nmpc_in.u_ref(model::kUs) = bounded(-m.velocity_damping * vy_V / m.velocity_gain);
      nmpc_in.u_ref(model::kUz) = bounded(out.reference.w_dot(2) / m.climb_gain);
      nmpc_in.u_ref(model::kUpsi) = bounded(out.reference.w_dot(3) / m.yaw_rate_gain);
    }
  }
  if (settings_.feedforward_target_motion) {
    nmpc_in.x_des_rate.head<4>() = out.reference.w_dot;  // x, y, z, psi move; v_V targets hold
  }
  out.x_des = nmpc_in.x_des;
  nmpc_in.dt = dt;

  NmpcOutput nmpc_out;
  const bool cold_start = !solver_.initialized();
  if (cold_start) {
    solver_t0_ = t;
    nmpc_in.t = 0;
    solver_.initialize(nmpc_in, nmpc_out);
  } else {
    nmpc_in.t = t - solver_t0_;
    solver_.update(nmpc_in, nmpc_out);
  }
  out.nmpc_status = nmpc_out.status;
  out.solve_us = nmpc_out.solve_time_us;
  out.residual = nmpc_out.residual_norm;
  out.iterations = nmpc_out.iterations;
  out.mode = in.hold ? ControlMode::kHold : ControlMode::kMission;
  const bool ok = nmpc_out.status == NmpcStatus::kOk && nmpc_out.u.allFinite();
  if (!ok) {
    // Start the solver afresh next tick; hover until a continuation step succeeds
    // (a cold start alone proves little: at T(0) = 0 it is trivially converged).
    solver_.reset();
    solver_fault_latched_ = true;
  } else if (!cold_start) {
    solver_fault_latched_ = false;
  }
  if (ok && !solver_fault_latched_) {
    out.u = nmpc_out.u;
    out.result = ControlResult::kOk;
  } else {
    // Never fly a faulty solution: u = 0 is the drone's own hover.
    out.u.setZero();
    out.mode = ControlMode::kHover;
    out.result = ControlResult::kSolverFault;
  }
  last_u_ = out.u;
  return out.result;
}

}  // namespace quadtrack::control
