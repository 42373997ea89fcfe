#include "quadtrack/control/nmpc/nmpc_solver.hpp"

#include <chrono>
#include <cmath>

#include "quadtrack/control/nmpc/detail/cgmres.hpp"
#include "quadtrack/control/nmpc/detail/quadrotor_ocp.hpp"

namespace quadtrack::control {
namespace detail {

class NmpcEngine : public Cgmres<QuadrotorOcp> {
 public:
  using Cgmres<QuadrotorOcp>::Cgmres;
  bool initialized = false;
  double horizon_s = 0;
};

namespace {

QuadrotorOcp make_ocp(const NmpcSettings& s) {
  return QuadrotorOcp(s.model, Eigen::Map<const QuadrotorOcp::X>(s.q.data()),
                      Eigen::Map<const QuadrotorOcp::U>(s.r.data()),
                      Eigen::Map<const QuadrotorOcp::X>(s.qf.data()));
}

CgmresSettings make_cgmres_settings(const NmpcSettings& s) {
  CgmresSettings c;
  c.steps = s.steps;
  c.gmres_iterations = s.gmres_iterations;
  c.horizon = s.horizon_s;
  c.alpha = s.horizon_alpha;
  c.zeta = s.zeta;
  c.dummy_weight = s.dummy_weight;
  c.analytic = s.jacobian == NmpcJacobian::kAnalytic;
  c.fd_step = s.fd_step;
  c.max_dt = s.max_dt_s;
  c.init_tolerance = s.init_tolerance;
  c.init_max_iterations = s.init_max_iterations;
  c.init_gmres_iterations = s.init_gmres_iterations;
  return c;
}

bool finite_input(const NmpcInput& in) {
  return in.x.allFinite() && in.x_des.allFinite() && in.x_des_rate.allFinite() &&
         in.u_ref.allFinite() && std::isfinite(in.t) && std::isfinite(in.dt) &&
         (in.stage_targets == nullptr || in.stage_targets->all_finite());
}

double microseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - start)
      .count();
}

}  // namespace
}  // namespace detail

const char* to_string(NmpcStatus status) {
  switch (status) {
    case NmpcStatus::kOk:
      return "ok";
    case NmpcStatus::kNotInitialized:
      return "not_initialized";
    case NmpcStatus::kInvalidInput:
      return "invalid_input";
    case NmpcStatus::kNotFinite:
      return "not_finite";
    case NmpcStatus::kDiverged:
      return "diverged";
  }
  return "unknown";
}

NmpcSolver::NmpcSolver(const NmpcSettings& settings) : settings_(settings) {
  settings_.validate();
  engine_ = std::make_unique<detail::NmpcEngine>(detail::make_ocp(settings_),
                                                 detail::make_cgmres_settings(settings_));
}

NmpcSolver::~NmpcSolver() = default;
NmpcSolver::NmpcSolver(NmpcSolver&&) noexcept = default;
NmpcSolver& NmpcSolver::operator=(NmpcSolver&&) noexcept = default;

namespace {

// Maps a solve's result to a status; a fault drops the solution and commands nothing.
NmpcStatus finish(detail::NmpcEngine& engine, const detail::CgmresResult& result,
                  double divergence_threshold, NmpcOutput& out) {
  out.residual_norm = result.residual;
  out.iterations = result.iterations;
  const model::Control u = engine.first_input();
  if (!result.finite || !std::isfinite(result.residual) || !u.allFinite()) {
    out.status = NmpcStatus::kNotFinite;
  } else if (result.residual > divergence_threshold) {
    out.status = NmpcStatus::kDiverged;
  } else {
    out.status = NmpcStatus::kOk;
    out.u = u;
    return out.status;
  }
  engine.initialized = false;
  return out.status;
}

}  // namespace

NmpcStatus NmpcSolver::initialize(const NmpcInput& input, NmpcOutput& output) {
  const auto start = std::chrono::steady_clock::now();
  output = NmpcOutput{};
  detail::NmpcEngine& e = *engine_;
  e.initialized = false;
  if (!detail::finite_input(input)) {
    output.status = NmpcStatus::kInvalidInput;
  } else {
    e.ocp().x_des = input.x_des;
    e.ocp().x_des_rate = input.x_des_rate;
    e.ocp().u_ref = input.u_ref;
    e.ocp().stage_targets = input.stage_targets;
    e.horizon_s = e.horizon(input.t);
    const auto result = e.initialize(input.x, input.t);
    e.initialized = true;
    finish(e, result, settings_.divergence_threshold, output);
  }
  output.solve_time_us = detail::microseconds_since(start);
  return output.status;
}

NmpcStatus NmpcSolver::update(const NmpcInput& input, NmpcOutput& output) {
  const auto start = std::chrono::steady_clock::now();
  output = NmpcOutput{};
  detail::NmpcEngine& e = *engine_;
  if (!e.initialized) {
    output.status = NmpcStatus::kNotInitialized;
  } else if (!detail::finite_input(input)) {
    output.status = NmpcStatus::kInvalidInput;
  } else {
    e.ocp().x_des = input.x_des;
    e.ocp().x_des_rate = input.x_des_rate;
    e.ocp().u_ref = input.u_ref;
    e.ocp().stage_targets = input.stage_targets;
    e.horizon_s = e.horizon(input.t);
    const auto result = e.update(input.x, input.t, input.dt);
    finish(e, result, settings_.divergence_threshold, output);
  }
  output.solve_time_us = detail::microseconds_since(start);
  return output.status;
}

bool NmpcSolver::initialized() const { return engine_->initialized; }
void NmpcSolver::reset() { engine_->initialized = false; }
const NmpcSettings& NmpcSolver::settings() const { return settings_; }
double NmpcSolver::horizon() const { return engine_->horizon_s; }
double NmpcSolver::horizon_at(double t) const { return engine_->horizon(t); }
model::Control NmpcSolver::input(int stage) const {
  return Eigen::Map<const model::Control>(engine_->solution() + stage * detail::NmpcEngine::nw);
}

}  // namespace quadtrack::control
