// The OCP (4)-(8) of the paper as a type with compile-time sizes, in the
// form the CGMRES core (cgmres.hpp) expects of any OCP:
//   nx, nu, nb, bounded[nb], u_min[nb], u_max[nb]   sizes and input bounds
//   Stage                          one stage's linearisation point and data
//   eval_f(stage)                  stage.f = f(stage.x, stage.u)   (forward pass)
//   linearize(stage)               stage.fx, stage.hx at .x, .u, .lmd (backward pass)
//   hu(stage)                      dH/du without the bound terms
//   df(stage, dx, du)              f_x dx + f_u du
//   dhx(stage, dx, du, dlmd)       H_xx dx + H_xu du + f_x' dlmd
//   dhu(stage, dx, du, dlmd)       H_ux dx + H_uu du + f_u' dlmd (without bound terms)
//   phix(x), dphix(dx)             terminal cost gradient and its tangent
//   huu_diagonal(stage)            diag(H_uu) without bound terms (for the preconditioner)
// with H = L + lmd' f, L = (x - x_des)' Q (x - x_des) + u' R u (no 1/2, as eq. 4).
#pragma once

#include <Eigen/Core>
#include <array>

#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::control::detail {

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

  struct Stage {
    X x;    // x_i
    U u;    // u_i
    X lmd;  // lambda_{i+1}
    model::StateJacobian fx;
    X f;   // f(x_i, u_i)
    X hx;  // dH/dx(x_i, u_i, lambda_{i+1})
  };

  QuadrotorOcp(const model::ModelParameters& parameters, const X& q, const U& r, const X& qf)
      : model_(parameters), fu_(model_.control_jacobian()), q2_(2 * q), r2_(2 * r), qf2_(2 * qf) {}

  X x_des = X::Zero();  // the target, constant over the horizon

  void eval_f(Stage& s) const { s.f = model_.dynamics(s.x, s.u); }

  void linearize(Stage& s) const {
    s.fx = model_.state_jacobian(s.x);
    s.hx.noalias() = q2_.cwiseProduct(s.x - x_des) + s.fx.transpose() * s.lmd;
  }

  U hu(const Stage& s) const { return r2_.cwiseProduct(s.u) + fu_.transpose() * s.lmd; }

  X df(const Stage& s, const X& dx, const U& du) const { return s.fx * dx + fu_ * du; }

  X dhx(const Stage& s, const X& dx, const U& /*du: f_u is constant, H_xu = 0*/,
        const X& dlmd) const {
    X out = q2_.cwiseProduct(dx) + s.fx.transpose() * dlmd;
    add_rotation_curvature(s, dx, out);
    return out;
  }

  U dhu(const Stage& /*s*/, const X& /*dx*/, const U& du, const X& dlmd) const {
    return r2_.cwiseProduct(du) + fu_.transpose() * dlmd;
  }

  U huu_diagonal(const Stage& /*s*/) const { return r2_; }

  X phix(const X& x) const { return qf2_.cwiseProduct(x - x_des); }
  X dphix(const X& dx) const { return qf2_.cwiseProduct(dx); }

 private:
  // lmd' f_xx dx. Eq. (3) rotates the vehicle velocity into the world frame,
  // [xdot; ydot] = R(psi) [vx; vy]; the model gives f and f_x but not this
  // second derivative. With R(psi) read off the model's Jacobian
  // (columns vx, vy of rows x, y), dR/dpsi = R J, J = [0 -1; 1 0]:
  //   g = lmd_xy' R v,  g_psipsi = -lmd_xy' R v,  g_psi,v = (R J)' lmd_xy.
  static void add_rotation_curvature(const Stage& s, const X& dx, X& out) {
    using model::kPsi;
    using model::kVx;
    using model::kVy;
    using model::kX;
    using model::kY;
    const double c = s.fx(kX, kVx);
    const double sn = s.fx(kY, kVx);
    const double lx = s.lmd(kX);
    const double ly = s.lmd(kY);
    const double g_pp = -(lx * s.f(kX) + ly * s.f(kY));  // -lmd_xy' R v
    const double g_pvx = -lx * sn + ly * c;
    const double g_pvy = -lx * c - ly * sn;
    out(kPsi) += g_pp * dx(kPsi) + g_pvx * dx(kVx) + g_pvy * dx(kVy);
    out(kVx) += g_pvx * dx(kPsi);
    out(kVy) += g_pvy * dx(kPsi);
  }

  model::QuadrotorModel model_;
  model::ControlJacobian fu_;
  X q2_;
  U r2_;
  X qf2_;
};

}  // namespace quadtrack::control::detail
