#include "quadtrack/control/controller.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/config/schema.hpp"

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
  const config::SchemaReader r(c, kControllerSchema, prefix);
  ControllerSettings s;
  s.rate_hz = r.number("rate_hz");
  s.feedforward_velocity = r.flag("nmpc.feedforward_velocity");
  s.feedforward_input = r.flag("nmpc.feedforward_input");
  s.feedforward_target_motion = r.flag("nmpc.feedforward_target_motion");
  s.preview = r.flag("nmpc.preview");
  s.estimator = estimation::EstimatorSettings::from_config(c, prefix + ".estimator");
  s.tpc = TpcSettings::from_config(c, prefix + ".tpc");
  s.nmpc = NmpcSettings::from_config(c, prefix + ".nmpc");
  ConvergenceSettings& conv = s.convergence;
  conv.enabled = r.flag("nmpc.convergence.enabled");
  conv.residual_limit = r.number("nmpc.convergence.residual_limit");
  conv.hold_s = r.number("nmpc.convergence.hold_s");
  conv.clear_limit = r.number("nmpc.convergence.clear_limit", 0, conv.residual_limit);
  conv.clear_s = r.number("nmpc.convergence.clear_s");
  MismatchSettings& mm = s.mismatch;
  mm.enabled = r.flag("mismatch.enabled");
  mm.ratio_limit = r.number("mismatch.ratio_limit");
  mm.hold_s = r.number("mismatch.hold_s");
  mm.repeat_s = r.number("mismatch.repeat_s");
  s.estimator.model = s.nmpc.model;  // one prediction model for the estimator and the NMPC
  // The command ring must reach back over the compensated latency plus a tick.
  const double ring_s = static_cast<double>(estimation::CommandHistory::kCapacity - 2) / s.rate_hz;
  if (s.estimator.latency_compensation_s > ring_s) {
    throw config::ConfigError(r.key("estimator.latency_compensation_s"),
                              "must be at most " + std::to_string(ring_s) +
                                  " s at this rate_hz (the command history holds " +
                                  std::to_string(estimation::CommandHistory::kCapacity) +
                                  " ticks)");
  }
  return s;
}

Controller::Controller(const ControllerSettings& settings, std::unique_ptr<Reference> mission)
    : settings_(settings),
      mission_(std::move(mission)),
      estimator_(settings.estimator),
      tpc_(settings.tpc),
      solver_(settings.nmpc),
      preview_(settings.nmpc.steps),
      mismatch_(settings.mismatch, settings.nmpc.model) {}

void Controller::reset() {
  estimator_.reset();
  has_measured_ = false;
  mismatch_.reset();
  reset_control();
}

void Controller::reset_control() {
  tpc_.reset();
  solver_.reset();
  solver_fault_latched_ = false;
  not_converged_ = above_ = below_ = false;
  has_last_t_ = false;
  last_u_.setZero();
}

ControlResult Controller::update(const ControllerInput& in, ControllerOutput& out) {
  const double t = in.t_s;
  out = ControllerOutput{};
  out.tick = tick_++;
  out.t = t;
  if (!std::isfinite(t)) {
    // No usable time: nothing can be predicted, sampled (a mission sampled at
    // NaN is undefined behaviour: UBSan found it) or integrated. Hover; the
    // state waits for the next tick with a finite time.
    out.mode = in.flying ? ControlMode::kHover : ControlMode::kIdle;
    out.result = in.flying ? ControlResult::kEstimateFault : ControlResult::kIdle;
    last_u_.setZero();
    return out.result;
  }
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
  out.pose_result = estimate.pose_result;
  out.pose_age_s = estimate.pose_age_s;
  out.x = estimate.x;

  const bool estimate_ok = out.estimate_status == estimation::EstimateStatus::kOk;
  {
    // A live mission (a followed target) learns the target and the vehicle first.
    ReferenceTick tick;
    tick.t_s = t;
    tick.active = in.flying && !in.hold && estimate_ok;
    tick.vehicle_valid = estimate_ok;
    tick.vehicle = out.x.head<4>();
    const double c = std::cos(out.x(kPsi)), s = std::sin(out.x(kPsi));
    tick.vehicle_velocity = {c * out.x(kVx) - s * out.x(kVy), s * out.x(kVx) + c * out.x(kVy), 0.0};
    tick.has_target = in.has_target;
    tick.target = in.target;
    mission_->advance(tick);
  }
  // The estimate is of t + lead (latency compensation): the reference and the
  // preview are taken at that time too, or the vehicle trails w by v * lead.
  const double lead = settings_.estimator.latency_compensation_s;
  if (in.hold) {
    out.reference = ReferenceSample{};
    out.reference.w = in.hold_target;
    out.reference.segment = -1;  // its own segment: entering hold resets the integrator
  } else {
    out.reference = mission_->sample(out.mission_t + lead);
  }
  const Target position = out.x.head<4>();
  // d (eq. 10) is the last measured pose against w at its time, not the
  // prediction against w(t + lead): the prediction is only as good as the model.
  if (estimation::accepted(estimate.pose_result)) {
    measured_ = in.pose;
    has_measured_ = true;
  }
  out.has_measured_pose = has_measured_;
  out.measured_pose = measured_;
  // The measured pose's mission time can be non-finite (a pose stamped at an
  // absurd time, a mission start far from it): then d is the prediction's, as
  // without a pose, and no reference is sampled at a time that is not one.
  const double measured_mission_t = measured_.t_s - mission_t0_;
  if (has_measured_ && (in.hold || std::isfinite(measured_mission_t))) {
    const Target w = in.hold ? in.hold_target : mission_->sample(measured_mission_t).w;
    out.d_m = Eigen::Vector3d(w(0) - measured_.x, w(1) - measured_.y, w(2) - measured_.z).norm();
  } else {
    out.d_m = (out.reference.w.head<3>() - position.head<3>()).norm();
  }

  const bool active = in.flying && estimate_ok;
  tpc_.update({out.reference, position, dt, active}, out.tpc);
  if (!in.flying || !estimate_ok) {
    out.mode = in.flying ? ControlMode::kHover : ControlMode::kIdle;
    out.result = in.flying ? ControlResult::kEstimateFault : ControlResult::kIdle;
    out.x_des.head<4>() = out.tpc.x_des;
    solver_.reset();  // restart cold from the state we next trust
    // On the ground a new flight is judged afresh; a brief estimate fault in
    // the air does not clear a convergence fault (only its hysteresis does).
    if (!in.flying) not_converged_ = above_ = below_ = false;
    last_u_.setZero();
    monitor_mismatch(in, out);
    return out.result;
  }

  NmpcInput nmpc_in;
  nmpc_in.x = out.x;
  nmpc_in.x_des.head<4>() = out.tpc.x_des;
  const Feedforward feedforward{settings_.feedforward_velocity, settings_.feedforward_input};
  apply_feedforward(feedforward, out.reference.w_dot, out.x(kPsi), settings_.nmpc.model,
                    nmpc_in.x_des, nmpc_in.u_ref);
  if (settings_.feedforward_target_motion) {
    nmpc_in.x_des_rate.head<4>() = out.reference.w_dot;  // x, y, z, psi move; v_V targets hold
  }
  const bool cold_start = !solver_.initialized();
  previewed_ = settings_.preview && !in.hold && mission_->known_in_advance();
  if (previewed_) {
    PreviewInput preview_in;
    preview_in.mission_t = out.mission_t + lead;
    preview_in.horizon_s = solver_.horizon_at(cold_start ? 0.0 : t - solver_t0_);
    preview_in.shift = out.tpc.shift;
    preview_in.x_des = out.tpc.x_des;
    preview_in.psi_rad = out.x(kPsi);
    preview_in.feedforward = feedforward;
    preview_in.model = settings_.nmpc.model;
    nmpc_in.stage_targets = &preview_.sample(*mission_, preview_in);
  }
  out.x_des = nmpc_in.x_des;
  nmpc_in.dt = dt;

  NmpcOutput nmpc_out;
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
  if (ok) monitor_convergence(t, nmpc_out.residual_norm);
  if (ok && !solver_fault_latched_ && !not_converged_) {
    out.u = nmpc_out.u;
    out.result = ControlResult::kOk;
  } else if (ok && !solver_fault_latched_) {
    // Not converged: the solution is not trusted; the solver keeps iterating
    // (from the state the hover leaves) so the residual can come down again.
    out.u.setZero();
    out.mode = ControlMode::kHover;
    out.result = ControlResult::kSolverNotConverged;
  } else {
    // Never fly a faulty solution: u = 0 is the drone's own hover.
    out.u.setZero();
    out.mode = ControlMode::kHover;
    out.result = ControlResult::kSolverFault;
  }
  last_u_ = out.u;
  monitor_mismatch(in, out);
  return out.result;
}

void Controller::monitor_mismatch(const ControllerInput& in, ControllerOutput& out) {
  MismatchInput m;
  m.t_s = out.t;
  m.active = out.result == ControlResult::kOk;
  m.has_pose = in.has_pose && estimation::accepted(out.pose_result);
  m.pose = in.pose;
  m.u = out.u;
  mismatch_.update(m, out.mismatch);
}

void Controller::monitor_convergence(double t, double residual) {
  const ConvergenceSettings& c = settings_.convergence;
  if (!c.enabled) return;
  constexpr double kEpsilon = 1e-9;  // s; tick times k * dt do not subtract exactly
  if (residual > c.residual_limit) {
    below_ = false;
    if (!above_) above_since_ = t;
    above_ = true;
    if (t - above_since_ >= c.hold_s - kEpsilon) not_converged_ = true;
  } else {
    above_ = false;
    if (residual <= c.clear_limit) {
      if (!below_) below_since_ = t;
      below_ = true;
      if (t - below_since_ >= c.clear_s - kEpsilon) not_converged_ = false;
    } else {
      below_ = false;
    }
  }
}

}  // namespace quadtrack::control
