// The OCP (4)-(8) of the paper as a type with compile-time sizes, in the
// form the CGMRES core (cgmres.hpp) expects of any OCP:
//   nx, nu, nb, bounded[nb], u_min[nb], u_max[nb]   sizes and input bounds
//   Stage                          one stage's linearisation point and data
//   eval_f(stage)                  stage.f = f(stage.x, stage.u)   (forward pass)
//   linearize(stage)               stage.fx, stage.hx at .x, .u, .lmd (backward pass)
//   hu(stage)                      dH/du without the bound terms
//   df(stage, dx, du, out)         out = f_x dx + f_u du
//   dhx(stage, dx, du, dlmd, out)  out = H_xx dx + H_xu du + f_x' dlmd
//   dhu(stage, dx, du, dlmd, out)  out = H_ux dx + H_uu du + f_u' dlmd (without bound terms)
//   phix(x, tau), dphix(dx, out)   terminal cost gradient (target at tau) and its tangent
// (the tangents on plain arrays)
//   huu_diagonal(stage)            diag(H_uu) without bound terms (for the preconditioner)
// with H = L + lmd' f, L = (x - x_des)' Q (x - x_des) + (u - u_ref)' R (u - u_ref)
// (no 1/2, as eq. 4; u_ref = 0 is the paper's u' R u).
#pragma once

#include <Eigen/Core>
#include <array>
#include <stdexcept>

#include "quadtrack/control/nmpc/detail/sparse_matrix.hpp"
#include "quadtrack/control/nmpc/stage_targets.hpp"
#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::control::detail {

// Where the model's Jacobians can be non-zero (eq. 3): rows x and y depend on
// psi and the velocities, the velocity rows on themselves (damping); each
// input drives one state. The values always come from the model; a test
// checks the model against these patterns.
inline constexpr std::array<Entry, 8> kStateJacobianPattern{{{model::kX, model::kPsi},
                                                             {model::kX, model::kVx},
                                                             {model::kX, model::kVy},
                                                             {model::kY, model::kPsi},
                                                             {model::kY, model::kVx},
                                                             {model::kY, model::kVy},
                                                             {model::kVx, model::kVx},
                                                             {model::kVy, model::kVy}}};
inline constexpr std::array<Entry, 4> kControlJacobianPattern{{{model::kZ, model::kUz},
                                                               {model::kPsi, model::kUpsi},
                                                               {model::kVx, model::kUf},
                                                               {model::kVy, model::kUs}}};

class QuadrotorOcp {
 public:
  static constexpr int nx = model::kStateDim;
  static constexpr int nu = model::kControlDim;
  static constexpr int nb = 4;  // bounded inputs: all four, |u_i| <= 1 (eq. 6)
  static constexpr std::array<int, nb> bounded{0, 1, 2, 3};
  static constexpr std::array<double, nb> u_min{-1, -1, -1, -1};
  static constexpr std::array<double, nb> u_max{1, 1, 1, 1};

  using X = Eigen::Matrix<double, nx, 1>;
  using U = Eigen::Matrix<double, nu, 1>;
  using StateJacobian = SparseMatrix<nx, nx, kStateJacobianPattern>;
  using ControlJacobian = SparseMatrix<nx, nu, kControlJacobianPattern>;

  struct Stage {
    double tau = 0;  // stage time within the horizon, s (where the moving target is)
    X x;             // x_i
    U u;             // u_i
    X lmd;           // lambda_{i+1}
    X f;             // f(x_i, u_i)
    X hx;            // dH/dx(x_i, u_i, lambda_{i+1})
    StateJacobian fx;
    double g_pp, g_pvx, g_pvy;  // lmd' f_xx: see add_rotation_curvature
  };

  QuadrotorOcp(const model::ModelParameters& parameters, const X& q, const U& r, const X& qf)
      : model_(parameters) {
    for (int k = 0; k < nx; ++k) {
      q2_[k] = 2 * q(k);
      qf2_[k] = 2 * qf(k);
    }
    for (int k = 0; k < nu; ++k) r2_[k] = 2 * r(k);
    const model::ControlJacobian fu = model_.control_jacobian();
    if (!ControlJacobian::covers(fu)) throw std::logic_error("f_u outside its sparsity pattern");
    fu_.gather(fu);
  }

  X x_des = X::Zero();       // the target at the start of the horizon
  X x_des_rate = X::Zero();  // its motion along the horizon: target(tau) = x_des + tau x_des_rate
  U u_ref = U::Zero();  // the input the cost pulls towards (0 in the paper); H_uu does not see it
  // Beyond the paper (mission preview): when set, the target and u_ref at each
  // tau come from here and the three above are not used.
  const StageTargets* stage_targets = nullptr;

  X target(double tau) const {
    return stage_targets ? stage_targets->x_des_at(tau) : X(x_des + tau * x_des_rate);
  }
  U input_ref(double tau) const { return stage_targets ? stage_targets->u_ref_at(tau) : u_ref; }

  void eval_f(Stage& s) const { s.f = model_.dynamics(s.x, s.u); }

  void linearize(Stage& s) const {
    s.fx.gather(model_.state_jacobian(s.x));
    const X target_here = target(s.tau);
    for (int k = 0; k < nx; ++k) s.hx(k) = q2_[k] * (s.x(k) - target_here(k));
    s.fx.add_transpose_product(s.lmd.data(), s.hx.data());
    // Eq. (3) rotates the vehicle velocity into the world frame,
    // [xdot; ydot] = R(psi) [vx; vy]; the model gives f and f_x but not the
    // second derivative lmd' f_xx. With R(psi) read off the model's Jacobian
    // (columns vx, vy of rows x, y) and dR/dpsi = R J, J = [0 -1; 1 0]:
    //   g = lmd_xy' R v,  g_psipsi = -lmd_xy' R v,  g_psi,v = (R J)' lmd_xy.
    using model::kVx;
    using model::kX;
    using model::kY;
    const double c = s.fx.at<kX, kVx>();
    const double sn = s.fx.at<kY, kVx>();
    const double lx = s.lmd(kX);
    const double ly = s.lmd(kY);
    s.g_pp = -(lx * s.f(kX) + ly * s.f(kY));
    s.g_pvx = -lx * sn + ly * c;
    s.g_pvy = -lx * c - ly * sn;
  }

  U hu(const Stage& s) const {
    U out;
    const U ref = input_ref(s.tau);
    for (int k = 0; k < nu; ++k) out(k) = r2_[k] * (s.u(k) - ref(k));
    fu_.add_transpose_product(s.lmd.data(), out.data());
    return out;
  }

  // The tangents work on plain arrays (nx, nu long) so that the sweeps stay in registers.
  void df(const Stage& s, const double* dx, const double* du, double* out) const {
    for (int k = 0; k < nx; ++k) out[k] = 0;
    s.fx.add_product(dx, out);
    fu_.add_product(du, out);
  }

  void dhx(const Stage& s, const double* dx, const double* /*du: f_u is constant, H_xu = 0*/,
           const double* dlmd, double* out) const {
    using model::kPsi;
    using model::kVx;
    using model::kVy;
    for (int k = 0; k < nx; ++k) out[k] = q2_[k] * dx[k];
    s.fx.add_transpose_product(dlmd, out);
    out[kPsi] += s.g_pp * dx[kPsi] + s.g_pvx * dx[kVx] + s.g_pvy * dx[kVy];
    out[kVx] += s.g_pvx * dx[kPsi];
    out[kVy] += s.g_pvy * dx[kPsi];
  }

  void dhu(const Stage& /*s*/, const double* /*dx*/, const double* du, const double* dlmd,
           double* out) const {
    for (int k = 0; k < nu; ++k) out[k] = r2_[k] * du[k];
    fu_.add_transpose_product(dlmd, out);
  }

  U huu_diagonal(const Stage& /*s*/) const { return Eigen::Map<const U>(r2_.data()); }

  X phix(const X& x, double tau) const {
    X out;
    const X target_here = target(tau);
    for (int k = 0; k < nx; ++k) out(k) = qf2_[k] * (x(k) - target_here(k));
    return out;
  }
  void dphix(const double* dx, double* out) const {
    for (int k = 0; k < nx; ++k) out[k] = qf2_[k] * dx[k];
  }

  const model::QuadrotorModel& model() const { return model_; }

 private:
  model::QuadrotorModel model_;
  ControlJacobian fu_;
  std::array<double, nx> q2_;
  std::array<double, nu> r2_;
  std::array<double, nx> qf2_;
};

}  // namespace quadtrack::control::detail
