// One control tick: estimate -> reference w(t) -> TPC -> NMPC -> command.
//
// Controller::update is the whole control law, shaped like ruckig's
// `Result update(const Input&, Output&)`: the verdict is the return value. It does no I/O, reads no
// clock (time comes in as an argument) and allocates nothing after construction, so the daemon,
// replay and the simulator all run exactly the same code. Its outputs carry everything one
// flight-log row needs.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "quadtrack/control/controller_schema.hpp"
#include "quadtrack/control/mismatch_monitor.hpp"
#include "quadtrack/control/nmpc/nmpc_solver.hpp"
#include "quadtrack/control/preview.hpp"
#include "quadtrack/control/reference/reference.hpp"
#include "quadtrack/control/tpc.hpp"
#include "quadtrack/estimation/state_estimator.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::control {

// "Not converged -> hover": the continuation's residual ||F|| (NmpcOutput::
// residual_norm) above residual_limit for hold_s is a fault; it clears once the
// residual has stayed at or below clear_limit (< residual_limit: hysteresis in
// level) for clear_s (in time). Keys `control.nmpc.convergence.*`.
struct ConvergenceSettings {
  bool enabled = kControllerSchema.flag("nmpc.convergence.enabled");
  // ||F||; clean flights stay below 0.03 (p99), noisy ones 0.6
  double residual_limit = kControllerSchema.number("nmpc.convergence.residual_limit");
  // s above the limit before the fault
  double hold_s = kControllerSchema.number("nmpc.convergence.hold_s");
  // ||F|| at or below which the fault may clear
  double clear_limit = kControllerSchema.number("nmpc.convergence.clear_limit");
  // s at or below clear_limit before it clears
  double clear_s = kControllerSchema.number("nmpc.convergence.clear_s");
};

struct ControllerSettings {
  // control loop rate; also the first tick's dt
  double rate_hz = kControllerSchema.number("rate_hz");
  // Beyond the paper: the NMPC's velocity targets are the reference's
  // derivative (in the vehicle frame) instead of 0.
  bool feedforward_velocity = kControllerSchema.flag("nmpc.feedforward_velocity");
  // Beyond the paper: the NMPC's input reference u_ref is the model's steady
  // input for the reference velocity (instead of 0), so the cost u' R u no
  // longer fights the input that holds the speed. Usually with the above.
  bool feedforward_input = kControllerSchema.flag("nmpc.feedforward_input");
  // Beyond the paper: the NMPC's position target moves along the horizon at
  // the reference's velocity (target(tau) = x_des + tau dw/dt) instead of
  // standing still; with both feed-forwards a ramp is feasible at zero cost.
  bool feedforward_target_motion = kControllerSchema.flag("nmpc.feedforward_target_motion");
  // Beyond the paper: mission preview (control/preview.hpp). Where the mission is
  // known in advance, the NMPC's target at tau along the horizon is the mission's
  // reference at t + tau (with the feed-forwards above at that point); overrides
  // feedforward_target_motion there. Hold keeps the single target.
  bool preview = kControllerSchema.flag("nmpc.preview");
  estimation::EstimatorSettings estimator;
  TpcSettings tpc;
  NmpcSettings nmpc;
  ConvergenceSettings convergence;
  MismatchSettings mismatch;  // `control.mismatch.*`: the in-flight model check

  // Reads `<prefix>.rate_hz`, `<prefix>.nmpc.*` (with the `feedforward_*` and `convergence.*`
  // keys),
  // `<prefix>.tpc.*`, `<prefix>.estimator.*` and the top-level `model.*`.
  static ControllerSettings from_config(const config::Config& config,
                                        const std::string& prefix = "control");
};

enum class ControlMode : std::uint8_t {
  kIdle,     // not flying: no command computed (u = 0)
  kMission,  // tracking the mission reference
  kHold,     // tracking a fixed hold target (the supervisor's hold)
  kHover,    // a fault: u = 0, the drone's own hover
};

// The verdict of one tick. Every value but kOk comes with u = 0 (the drone's
// own hover); the faults are what the supervisor hovers (then lands) on.
enum class ControlResult : std::uint8_t {
  kOk,                  // u is the NMPC's command (mode kMission or kHold)
  kIdle,                // not flying (input.flying false): nothing computed, not a fault
  kEstimateFault,       // no usable state estimate (no pose, pose stale, velocity stale)
  kSolverFault,         // the solver failed (non-finite, diverged, invalid input), latched
                        // until a continuation step succeeds again
  kSolverNotConverged,  // residual above control.nmpc.convergence.residual_limit for
                        // longer than ...hold_s; clears after ...clear_s below the limit
};
const char* to_string(ControlMode mode);
const char* to_string(ControlResult result);
constexpr bool is_fault(ControlResult result) {
  return result != ControlResult::kOk && result != ControlResult::kIdle;
}

struct ControllerInput {
  double t_s = 0;         // time of this tick on the controller's clock
  bool has_pose = false;  // a new mocap pose since the last tick
  estimation::PoseMeasurement pose;
  bool has_velocity = false;  // a new navdata velocity since the last tick
  estimation::VelocityMeasurement velocity;
  bool flying = true;  // airborne and under this controller (the supervisor decides)
  bool hold = false;   // track hold_target instead of the mission
  Target hold_target = Target::Zero();
  // A new pose of the mission's live target (mission.type follow) since the
  // last tick; planned missions ignore it.
  bool has_target = false;
  TargetObservation target;
};

// Everything one flight-log row needs.
struct ControllerOutput {
  std::uint64_t tick = 0;
  double t = 0;          // controller time of this tick, s
  double mission_t = 0;  // time since start_mission(), s
  ControlMode mode = ControlMode::kIdle;
  ControlResult result = ControlResult::kIdle;  // the value update() returned
  estimation::EstimateStatus estimate_status = estimation::EstimateStatus::kNoPose;
  // The estimator's verdict on input.pose (kNone without one): a refused pose
  // (estimation::accepted false) is no news of the vehicle.
  estimation::MeasurementResult pose_result = estimation::MeasurementResult::kNone;
  double pose_age_s = 0;
  ReferenceSample reference;                  // w, dw/dt, segment
  TpcOutput tpc;                              // error, shift, integral, clamping
  model::State x = model::State::Zero();      // estimated state
  model::State x_des = model::State::Zero();  // the NMPC's target
  model::Control u = model::Control::Zero();  // the command
  // eq. (10): |w - p| over x, y, z, p the last accepted mocap pose and w at its
  // time (before any pose: the estimate against `reference`). `reference` is
  // w(t + latency_compensation_s): the time the estimate is predicted to.
  double d_m = 0;
  NmpcStatus nmpc_status = NmpcStatus::kNotInitialized;
  double solve_us = 0;
  double residual = 0;
  int iterations = 0;
  // The newest mocap pose the estimator accepted, as measured (not filtered,
  // not predicted): what tools/quadtrack-identify fits the response to.
  bool has_measured_pose = false;  // false until the first accepted pose
  estimation::PoseMeasurement measured_pose;
  // Does the drone respond as the model says (control/mismatch_monitor.hpp)?
  MismatchStatus mismatch;
};

class Controller {
 public:
  // Builds the solver (all allocation happens here). Throws config::ConfigError
  // on invalid settings.
  Controller(const ControllerSettings& settings, std::unique_ptr<Reference> mission);

  // One tick at input.t_s. Fills every field of output; allocates nothing.
  ControlResult update(const ControllerInput& input, ControllerOutput& output);

  // Mission time 0 is at controller time t0 (default 0).
  void start_mission(double t0) { mission_t0_ = t0; }
  // Forgets the estimate, the TPC integrator and the solution.
  void reset();
  // Forgets the TPC integrator and the solution but keeps the state estimate:
  // for a controller taking over in flight, whose estimator was kept current.
  void reset_control();

  const ControllerSettings& settings() const { return settings_; }
  const Reference& mission() const { return *mission_; }
  const estimation::StateEstimator& estimator() const { return estimator_; }
  const NmpcSolver& solver() const { return solver_; }
  // The preview the last tick handed the NMPC (valid if it used one), for logs and tests.
  const MissionPreview& preview() const { return preview_; }
  bool previewed_last_tick() const { return previewed_; }

 private:
  // Updates the convergence fault from this tick's residual at time t.
  void monitor_convergence(double t, double residual);
  // Feeds this tick's measured pose and command to the mismatch monitor.
  void monitor_mismatch(const ControllerInput& in, ControllerOutput& out);

  ControllerSettings settings_;
  std::unique_ptr<Reference> mission_;
  estimation::StateEstimator estimator_;
  TargetPositionControl tpc_;
  NmpcSolver solver_;
  MissionPreview preview_;  // its buffer is sized here (steps + 1 points)
  MismatchMonitor mismatch_;
  double mission_t0_ = 0;
  double solver_t0_ = 0;
  bool solver_fault_latched_ = false;  // hover until a continuation step succeeds again
  // Convergence monitor: whether and since when the residual has been above
  // the limit / at or below the clear limit.
  bool not_converged_ = false;
  bool above_ = false, below_ = false;
  double above_since_ = 0, below_since_ = 0;
  bool has_last_t_ = false;
  double last_t_ = 0;
  model::Control last_u_ = model::Control::Zero();  // the last command output (sent)
  std::uint64_t tick_ = 0;
  bool previewed_ = false;
  bool has_measured_ = false;
  estimation::PoseMeasurement measured_;  // the last accepted pose, for d and the log
};

}  // namespace quadtrack::control
