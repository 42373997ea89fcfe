// The NMPC of the paper (OCP (4)-(8)) solved with the continuation/GMRES method
// (Ohtsuka 2004): one continuation step per control tick, warm-started from the
// previous solution; the first solution is converged by Newton-GMRES.
//
// Input bounds |u_i| <= 1 are equality constraints u_i^2 + v_i^2 - 1 = 0 with
// dummy inputs v_i, multipliers mu_i and a small linear penalty -r_d v_i; after
// each step every (u_i, v_i) is put back on its circle, so no command leaves
// the bounds. initialize() and update() allocate nothing; their compute time is
// reported, never asserted. Internals: detail/cgmres.hpp (the method, generic
// over an OCP type) and detail/quadrotor_ocp.hpp (this OCP).
#pragma once

#include <array>
#include <memory>
#include <string>

#include "quadtrack/control/nmpc/nmpc_schema.hpp"
#include "quadtrack/control/nmpc/stage_targets.hpp"
#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::control {

namespace detail {
class NmpcEngine;  // the CGMRES over the OCP type (detail/cgmres.hpp)
}

// How the solver forms products of the optimality Jacobian with a vector.
enum class NmpcJacobian {
  kAnalytic,          // linearise once per update, each product a linear forward/backward sweep
  kFiniteDifference,  // Ohtsuka's forward differences of the nonlinear residual
};

struct NmpcSettings {
  // Defaults and ranges: control/nmpc/nmpc_schema.hpp.
  double horizon_s = kNmpcSchema.number("horizon_s");          // T_f, s
  double horizon_alpha = kNmpcSchema.number("horizon_alpha");  // 1/s
  int steps = kNmpcSchema.integer("steps");                    // N
  int gmres_iterations = kNmpcSchema.integer("gmres_iterations");
  double zeta = kNmpcSchema.number("zeta");                  // 1/s
  std::array<double, 6> q = kNmpcSchema.list<6>("q");        // diag(Q), eq. (8)
  std::array<double, 4> r = kNmpcSchema.list<4>("r");        // diag(R), eq. (8)
  std::array<double, 6> qf = kNmpcSchema.list<6>("qf");      // diag(Q_f); the paper has none
  double dummy_weight = kNmpcSchema.number("dummy_weight");  // r_d
  NmpcJacobian jacobian = kNmpcSchema.choice("jacobian") == "analytic"
                              ? NmpcJacobian::kAnalytic
                              : NmpcJacobian::kFiniteDifference;
  double fd_step = kNmpcSchema.number("fd_step");
  double max_dt_s = kNmpcSchema.number("max_dt_s");
  double init_tolerance = kNmpcSchema.number("init_tolerance");
  int init_max_iterations = kNmpcSchema.integer("init_max_iterations");
  int init_gmres_iterations = kNmpcSchema.integer("init_gmres_iterations");
  double divergence_threshold = kNmpcSchema.number("divergence_threshold");
  model::ModelParameters model;  // the prediction model (top-level `model.*`)

  // Reads `<prefix>.*` and the top-level `model.*`; throws config::ConfigError
  // naming the key, the value and the limit. Does not read
  // `<prefix>.feedforward_velocity` or `<prefix>.feedforward_input` (the controller's keys).
  static NmpcSettings from_config(const config::Config& config,
                                  const std::string& prefix = "control.nmpc");
  // Checks the invariants from_config enforces (for settings built in code);
  // throws config::ConfigError with the key under `prefix`.
  void validate(const std::string& prefix = "control.nmpc") const;
};

enum class NmpcStatus {
  kOk,
  kNotInitialized,  // update() before initialize(), or after reset() or a fault
  kInvalidInput,    // a non-finite state, target, target rate, u_ref, t or dt: the solution is left
                    // untouched
  kNotFinite,       // the solution became NaN/inf: it is dropped (initialize() again)
  kDiverged,        // ||F|| above divergence_threshold: it is dropped (initialize() again)
};
const char* to_string(NmpcStatus status);

struct NmpcInput {
  model::State x = model::State::Zero();      // measured state
  model::State x_des = model::State::Zero();  // target at the start of the horizon
  // Its motion along the horizon, target(tau) = x_des + tau x_des_rate; 0 (the
  // paper) holds the target still. Beyond the paper: the reference's velocity.
  model::State x_des_rate = model::State::Zero();
  // Input the cost R pulls towards, (u - u_ref)' R (u - u_ref); 0 is the paper's
  // u' R u. Beyond the paper: the steady input of the target (input feed-forward).
  model::Control u_ref = model::Control::Zero();
  // Beyond the paper (mission preview): a target and u_ref per point of the
  // horizon; when set, x_des, x_des_rate and u_ref above are not used. Not owned;
  // it must live until the call returns.
  const StageTargets* stage_targets = nullptr;
  double t = 0;      // s since initialize() (sets the horizon T(t))
  double dt = 0.01;  // s since the last update; the step is clamped to [0, min(max_dt_s, 1/zeta)]
};

struct NmpcOutput {
  model::Control u = model::Control::Zero();  // first input of the solution; zero unless kOk
  // ||F|| of the solution at this input's state and time: before the step
  // (update), after the Newton iterations (initialize).
  double residual_norm = 0;
  int iterations = 0;        // GMRES iterations (update) or Newton iterations (initialize)
  double solve_time_us = 0;  // compute time of this call (steady_clock), for reports only
  NmpcStatus status = NmpcStatus::kNotInitialized;
};

class NmpcSolver {
 public:
  // Validates the settings (throws config::ConfigError) and allocates everything.
  explicit NmpcSolver(const NmpcSettings& settings);
  ~NmpcSolver();
  NmpcSolver(NmpcSolver&&) noexcept;
  NmpcSolver& operator=(NmpcSolver&&) noexcept;
  NmpcSolver(const NmpcSolver&) = delete;
  NmpcSolver& operator=(const NmpcSolver&) = delete;

  // Newton-GMRES cold start at input.t (usually 0) from u = 0; kOk if the
  // result is finite and below divergence_threshold (residual in output).
  NmpcStatus initialize(const NmpcInput& input, NmpcOutput& output);
  // One continuation step. Allocates nothing.
  NmpcStatus update(const NmpcInput& input, NmpcOutput& output);
  bool initialized() const;
  // Drops the solution: the next update() returns kNotInitialized until initialize().
  void reset();
  const NmpcSettings& settings() const;

  // The horizon T(t) in use at the last call, s.
  double horizon() const;
  // The horizon T(t) = T_f (1 - exp(-alpha t)) at solver time t (as NmpcInput::t), s.
  double horizon_at(double t) const;
  // Input of stage i (0 <= i < steps) of the current solution, for logs and tests.
  model::Control input(int stage) const;

 private:
  NmpcSettings settings_;
  std::unique_ptr<detail::NmpcEngine> engine_;
};

}  // namespace quadtrack::control
