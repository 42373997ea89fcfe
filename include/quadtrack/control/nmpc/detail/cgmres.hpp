// Single-shooting continuation/GMRES (Ohtsuka 2004) over an OCP type with
// compile-time sizes (see quadrotor_ocp.hpp for what the OCP provides).
//
// Unknowns per stage: [u (nu), v (nb), mu (nb)]; the optimality residual per
// stage is [H_u, H_v, C] with C_j = (u_j - ubar_j)^2 + v_j^2 - rho_j^2 and the
// dummy penalty -r_d v_j in L. Forward Euler over the horizon T(t) in N steps:
//   x_{i+1} = x_i + dtau f(x_i, u_i),  lmd_N = phi_x(x_N),
//   lmd_i = lmd_{i+1} + dtau H_x(x_i, u_i, lmd_{i+1}),  F_i = H_{u,v,mu}(., lmd_{i+1}).
// The continuation solves F_U Udot = -zeta F - F_x xdot - F_t with k_max GMRES
// iterations, warm-started from the last Udot. Products with the Jacobian are
// either forward differences of F (Ohtsuka) or exact tangent sweeps about the
// linearisation made once per update (no trigonometry in the sweeps).
//
// The rows H_v and C of each bound are local to their stage and linear in
// (dv, dmu), so they are eliminated before GMRES: it runs on the input
// increments du alone (nu per stage, a third of the unknowns), the operator
// becomes F_uu + diag(D) with D = 2 mu (1 + p^2 / v^2), p = u - ubar, and is
// preconditioned by the inverse of its stage diagonal. Then dv, dmu follow
// from du stage by stage:
//   dv = (b_C - 2 p du) / (2 v),  dmu = (b_v - 2 mu dv) / (2 v),
//   reduced right-hand side  b_u - (p / v) b_v + (mu p / v^2) b_C.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "quadtrack/control/nmpc/detail/gmres.hpp"

namespace quadtrack::control::detail {

struct CgmresSettings {
  int steps = 20;
  int gmres_iterations = 5;
  double horizon = 1.0;  // T_f, s
  double alpha = 1.0;    // 1/s
  double zeta = 100.0;   // 1/s
  double dummy_weight = 0.01;
  bool analytic = true;
  double fd_step = 1e-8;
  double max_dt = 0.1;  // s
  double init_tolerance = 1e-8;
  int init_max_iterations = 50;
  int init_gmres_iterations = 40;
};

// What one solve reports.
struct CgmresResult {
  double residual = 0;  // ||F|| at the start of the step (update) or at the end (initialize)
  int iterations = 0;
  bool finite = true;  // the solution is finite
};

template <typename Ocp>
class Cgmres {
 public:
  static constexpr int nx = Ocp::nx;
  static constexpr int nu = Ocp::nu;
  static constexpr int nb = Ocp::nb;
  static constexpr int nw = nu + 2 * nb;  // unknowns per stage
  using X = typename Ocp::X;
  using U = typename Ocp::U;
  using Stage = typename Ocp::Stage;
  using Vector = Eigen::Map<Eigen::VectorXd>;
  using ConstVector = Eigen::Map<const Eigen::VectorXd>;

  Cgmres(const Ocp& ocp, const CgmresSettings& settings)
      : ocp_(ocp),
        s_(settings),
        n_(settings.steps),
        dim_(nw * settings.steps),
        reduced_dim_(nu * settings.steps),
        stages_(n_),
        scratch_stages_(n_),
        dxs_(n_),
        elim_(n_),
        sol_(dim_),
        udot_(dim_),
        f_(dim_),
        f1_(dim_),
        trial_(dim_),
        delta_(dim_),
        expanded_(dim_),
        product_(dim_),
        du_(reduced_dim_),
        gmres_(reduced_dim_, std::max(settings.gmres_iterations, settings.init_gmres_iterations)) {
    for (int j = 0; j < nb; ++j) {
      ubar_[j] = 0.5 * (Ocp::u_max[j] + Ocp::u_min[j]);
      rho_[j] = 0.5 * (Ocp::u_max[j] - Ocp::u_min[j]);
    }
    reset_guess();
  }

  Ocp& ocp() { return ocp_; }
  const Ocp& ocp() const { return ocp_; }
  const CgmresSettings& settings() const { return s_; }
  int steps() const { return n_; }
  int dim() const { return dim_; }
  int reduced_dim() const { return reduced_dim_; }

  double horizon(double t) const {
    return s_.horizon * (1.0 - std::exp(-s_.alpha * std::max(t, 0.0)));
  }
  double horizon_rate(double t) const {
    return s_.horizon * s_.alpha * std::exp(-s_.alpha * std::max(t, 0.0));
  }

  const double* solution() const { return sol_.data(); }
  double* solution() { return sol_.data(); }
  U first_input() const { return Eigen::Map<const U>(sol_.data()); }

  // u = the bounds' centres, v = rho, mu making H_v = 0: a feasible start.
  void reset_guess() {
    for (int i = 0; i < n_; ++i) {
      double* w = sol_.data() + i * nw;
      for (int k = 0; k < nu; ++k) w[k] = 0;
      for (int j = 0; j < nb; ++j) {
        w[Ocp::bounded[j]] = ubar_[j];
        w[nu + j] = rho_[j];
        w[nu + nb + j] = s_.dummy_weight / (2 * rho_[j]);
      }
    }
    std::fill(udot_.begin(), udot_.end(), 0.0);
    std::fill(du_.begin(), du_.end(), 0.0);
  }

  // F(sol; x0, dtau) into out; the stages keep the linearisation point.
  void residual(const double* sol, const X& x0, double dtau, double* out, Stage* st) const {
    X x = x0;
    for (int i = 0; i < n_; ++i) {
      Stage& s = st[i];
      s.x = x;
      s.tau = i * dtau;
      s.u = Eigen::Map<const U>(sol + i * nw);
      ocp_.eval_f(s);
      x = s.x + dtau * s.f;
    }
    X lmd = ocp_.phix(x, n_ * dtau);
    for (int i = n_ - 1; i >= 0; --i) {
      Stage& s = st[i];
      s.lmd = lmd;
      ocp_.linearize(s);
      const double* w = sol + i * nw;
      double* r = out + i * nw;
      Eigen::Map<U>{r} = ocp_.hu(s);
      for (int j = 0; j < nb; ++j) {
        const double du = w[Ocp::bounded[j]] - ubar_[j];
        const double v = w[nu + j];
        const double mu = w[nu + nb + j];
        r[Ocp::bounded[j]] += 2 * mu * du;
        r[nu + j] = -s_.dummy_weight + 2 * mu * v;
        r[nu + nb + j] = du * du + v * v - rho_[j] * rho_[j];
      }
      lmd += dtau * s.hx;
    }
  }

  // The GMRES preconditioner and the reduced operator's stage terms, as callables.
  auto preconditioner() const {
    return [this](const double* in, double* out) { precondition(in, out); };
  }

  // The stage terms of the reduced operator: D du on the bounded inputs.
  auto reduced_diagonal() const {
    return [this](int i, const double* du, double* r) {
      if (du == nullptr) return;
      for (int k = 0; k < nu; ++k) r[k] += elim_[i].d[k] * du[k];
    };
  }

  // Linearises at (sol_, x0, T(t)) and writes F there into f_ (the main stages).
  double linearize(const X& x0, double t) {
    dtau_ = horizon(t) / n_;
    residual(sol_.data(), x0, dtau_, f_.data(), stages_.data());
    build_elimination();
    return norm(f_.data(), dim_);
  }
  const double* last_residual() const { return f_.data(); }

  // Full-space products at the last linearize() (at sol_, dtau_), for tests:
  // out = F_U dsol + F_x dx0 + F_dtau ddtau (dsol may be null: 0), and F_U dsol.
  void tangent(const double* dsol, const X& dx0, double ddtau, double* out) {
    const auto bounds = [&](int i, const double* d, double* r) { full_bound_rows(i, d, r); };
    if (dsol == nullptr) {
      sweep<false, true>(nullptr, nw, dx0.data(), ddtau, out, nw, bounds);
    } else {
      sweep<true, true>(dsol, nw, dx0.data(), ddtau, out, nw, bounds);
    }
  }
  void jacobian_product(const double* dsol, double* out) {
    const auto bounds = [&](int i, const double* d, double* r) { full_bound_rows(i, d, r); };
    sweep<true, false>(dsol, nw, nullptr, 0.0, out, nw, bounds);
  }

  // The GMRES operator (F_uu + diag(D)) du, nu per stage.
  void reduced_product(const double* du, double* out) {
    sweep<true, false>(du, nu, nullptr, 0.0, out, nu, reduced_diagonal());
  }
  // out = M in: the inverse of the reduced operator's stage diagonal
  // (exact where the horizon is zero and the stages decouple).
  void precondition(const double* __restrict in, double* __restrict out) const {
    for (int i = 0; i < n_; ++i) {
      for (int k = 0; k < nu; ++k) out[i * nu + k] = in[i * nu + k] * elim_[i].m_inv[k];
    }
  }
  // Full-space direction of du with the bound rows held: dv = -(p/v) du, dmu = (mu p / v^2) du.
  void expand(const double* du, double* out) const {
    for (int i = 0; i < n_; ++i) {
      const Elimination& e = elim_[i];
      const double* d = du + i * nu;
      double* w = out + i * nw;
      for (int k = 0; k < nu; ++k) w[k] = d[k];
      for (int j = 0; j < nb; ++j) {
        w[nu + j] = -e.a[j] * d[Ocp::bounded[j]];
        w[nu + nb + j] = e.c[j] * d[Ocp::bounded[j]];
      }
    }
  }
  // Reduced right-hand side of a full one: b_u - (p / v) b_v + (mu p / v^2) b_C.
  void reduce(const double* full, double* out) const {
    for (int i = 0; i < n_; ++i) {
      const Elimination& e = elim_[i];
      const double* b = full + i * nw;
      double* r = out + i * nu;
      for (int k = 0; k < nu; ++k) r[k] = b[k];
      for (int j = 0; j < nb; ++j) {
        r[Ocp::bounded[j]] += -e.a[j] * b[nu + j] + e.c[j] * b[nu + nb + j];
      }
    }
  }

  // Newton-GMRES with backtracking on ||F|| at fixed (x0, t).
  CgmresResult initialize(const X& x0, double t) {
    reset_guess();
    CgmresResult result;
    const double dtau = horizon(t) / n_;
    double fnorm = linearize(x0, t);
    for (; result.iterations < s_.init_max_iterations; ++result.iterations) {
      if (!std::isfinite(fnorm) || fnorm <= s_.init_tolerance) break;
      // Newton step F_U delta = -F, reduced, from du = 0: r0 = -L F.
      reduce(f_.data(), gmres_.initial_residual());
      Vector(gmres_.initial_residual(), reduced_dim_) *= -1.0;
      std::fill(du_.begin(), du_.end(), 0.0);
      double gmres_residual = 0;
      if (s_.analytic) {
        gmres_.solve([this](const double* in, double* out) { reduced_product(in, out); },
                     preconditioner(), du_.data(), s_.init_gmres_iterations, gmres_residual);
      } else {
        gmres_.solve([&](const double* in,
                         double* out) { reduced_fd_product(in, x0, dtau, f_.data(), out); },
                     preconditioner(), du_.data(), s_.init_gmres_iterations, gmres_residual);
      }
      recover(du_.data(), -1.0, delta_.data());
      double step = 1.0;
      bool accepted = false;
      for (int halvings = 0; halvings < 30 && !accepted; ++halvings, step *= 0.5) {
        advance(sol_.data(), delta_.data(), step, trial_.data());
        project_bounds(trial_.data());
        residual(trial_.data(), x0, dtau, f1_.data(), scratch_stages_.data());
        const double trial_norm = norm(f1_.data(), dim_);
        accepted = std::isfinite(trial_norm) && trial_norm <= (1.0 - 1e-4 * step) * fnorm;
      }
      if (!accepted) break;  // no descent along the Newton direction: keep the best point
      sol_.swap(trial_);
      fnorm = linearize(x0, t);
    }
    std::fill(udot_.begin(), udot_.end(), 0.0);
    std::fill(du_.begin(), du_.end(), 0.0);
    result.residual = fnorm;
    result.finite = std::isfinite(fnorm) && all_finite(sol_);
    return result;
  }

  // One continuation step from the state x0 at time t, advancing by dt.
  CgmresResult update(const X& x0, double t, double dt) {
    CgmresResult result;
    const double fnorm = linearize(x0, t);
    result.residual = fnorm;
    if (!std::isfinite(fnorm)) {
      result.finite = false;
      return result;
    }
    const X xdot = stages_[0].f;  // f(x0, u_0): the state's rate the step anticipates
    const double dtau_rate = horizon_rate(t) / n_;
    // GMRES on the reduced F_U Udot = -zeta F - F_x xdot - F_t from the last du;
    // its initial residual in one product:
    //   r0 = -zeta L F - L (F_U E du + F_x xdot + F_t)   (the last term's bound rows are 0).
    double* r0 = gmres_.initial_residual();
    double gmres_residual = 0;
    if (s_.analytic) {
      sweep<true, true>(du_.data(), nu, xdot.data(), dtau_rate, r0, nu, reduced_diagonal());
      reduce(f_.data(), product_.data());
      for (int i = 0; i < reduced_dim_; ++i) r0[i] = -s_.zeta * product_[i] - r0[i];
      result.iterations =
          gmres_.solve([this](const double* in, double* out) { reduced_product(in, out); },
                       preconditioner(), du_.data(), s_.gmres_iterations, gmres_residual);
    } else {
      // Ohtsuka's forward differences: the products at (x + h xdot, t + h), and
      // F_U Udot + F_x xdot + F_t ~ (F(U + h Udot, x + h xdot, t + h) - F) / h
      // (with h shortened for a long Udot).
      const double h = s_.fd_step;
      const X x1 = x0 + h * xdot;
      const double dtau1 = horizon(t + h) / n_;
      residual(sol_.data(), x1, dtau1, f1_.data(), scratch_stages_.data());
      expand(du_.data(), expanded_.data());
      const double h0 = fd_step_for(expanded_.data());
      fd_product(expanded_.data(), x0 + h0 * xdot, horizon(t + h0) / n_, f_.data(), product_.data(),
                 h0);
      for (int i = 0; i < dim_; ++i) product_[i] = -s_.zeta * f_[i] - product_[i];
      reduce(product_.data(), r0);
      result.iterations =
          gmres_.solve([&](const double* in,
                           double* out) { reduced_fd_product(in, x1, dtau1, f1_.data(), out); },
                       preconditioner(), du_.data(), s_.gmres_iterations, gmres_residual);
    }
    recover(du_.data(), -s_.zeta, udot_.data());
    // A step longer than 1/zeta would overshoot the Newton step the zeta term asks for.
    const double step = std::clamp(dt, 0.0, std::min(s_.max_dt, 1.0 / s_.zeta));
    advance(sol_.data(), udot_.data(), step, sol_.data());
    project_bounds(sol_.data());
    result.finite = all_finite(sol_);
    return result;
  }

  // (F(sol + h in; x, dtau) - f_base) / h, for the finite-difference mode.
  void fd_product(const double* in, const X& x, double dtau, const double* f_base, double* out,
                  double h) {
    for (int i = 0; i < dim_; ++i) trial_[i] = sol_[i] + h * in[i];
    residual(trial_.data(), x, dtau, out, scratch_stages_.data());
    for (int i = 0; i < dim_; ++i) out[i] = (out[i] - f_base[i]) / h;
  }
  // The difference step for a direction: fd_step for |d| <= 1, shorter for
  // longer ones (the eliminated dv, dmu grow like 1/v^2 near a bound), so the
  // perturbation of U stays within fd_step.
  double fd_step_for(const double* d) const { return s_.fd_step / std::max(1.0, norm(d, dim_)); }

 private:
  struct Elimination {  // per stage, at the linearisation; see the file comment
    double a[nb];       // p / v
    double c[nb];       // mu p / v^2
    double mv[nb];      // mu / v
    double inv2v[nb];   // 1 / (2 v)
    double d[nu];       // D on the bounded inputs, 0 on free ones
    double m_inv[nu];   // 1 / (H_uu,kk + D_k)
  };

  void build_elimination() {
    for (int i = 0; i < n_; ++i) {
      Elimination& e = elim_[i];
      const double* w = sol_.data() + i * nw;
      const U huu = ocp_.huu_diagonal(stages_[i]);
      for (int k = 0; k < nu; ++k) e.d[k] = 0;
      for (int j = 0; j < nb; ++j) {
        const int k = Ocp::bounded[j];
        const double p = w[k] - ubar_[j];
        const double v = w[nu + j];
        const double mu = w[nu + nb + j];
        const double inv_v = invert(v);  // v > 0: advance() keeps it so
        e.a[j] = p * inv_v;
        e.mv[j] = mu * inv_v;
        e.c[j] = e.mv[j] * e.a[j];
        e.inv2v[j] = 0.5 * inv_v;
        e.d[k] = 2 * mu + 2 * p * e.c[j];
      }
      for (int k = 0; k < nu; ++k) e.m_inv[k] = invert(huu(k) + e.d[k]);
    }
  }

  // out (full) = E du + the particular solution of the bound rows for the
  // right-hand side `scale` F: dv = (scale F_C / 2 - p du) / v, dmu = (scale F_v / 2 - mu dv) / v.
  void recover(const double* du, double scale, double* out) const {
    for (int i = 0; i < n_; ++i) {
      const Elimination& e = elim_[i];
      const double* d = du + i * nu;
      const double* f = f_.data() + i * nw;
      double* w = out + i * nw;
      for (int k = 0; k < nu; ++k) w[k] = d[k];
      for (int j = 0; j < nb; ++j) {
        const double dv = scale * f[nu + nb + j] * e.inv2v[j] - e.a[j] * d[Ocp::bounded[j]];
        w[nu + j] = dv;
        w[nu + nb + j] = scale * f[nu + j] * e.inv2v[j] - e.mv[j] * dv;
      }
    }
  }

  // L (F_U E du) by forward differences about (x, dtau) with base f_base.
  void reduced_fd_product(const double* du, const X& x, double dtau, const double* f_base,
                          double* out) {
    expand(du, expanded_.data());
    fd_product(expanded_.data(), x, dtau, f_base, product_.data(), fd_step_for(expanded_.data()));
    reduce(product_.data(), out);
  }

  // The bound terms of the full Jacobian: u rows, and the rows H_v and C.
  void full_bound_rows(int i, const double* d, double* r) const {
    const double* w = sol_.data() + i * nw;
    for (int j = 0; j < nb; ++j) {
      const int k = Ocp::bounded[j];
      const double p = w[k] - ubar_[j];
      const double v = w[nu + j];
      const double mu = w[nu + nb + j];
      const double du = d ? d[k] : 0.0;
      const double dv = d ? d[nu + j] : 0.0;
      const double dmu = d ? d[nu + nb + j] : 0.0;
      r[k] += 2 * (mu * du + p * dmu);
      r[nu + j] = 2 * (mu * dv + v * dmu);
      r[nu + nb + j] = 2 * (p * du + v * dv);
    }
  }

  // The tangent sweep: forward over the states, backward over the costates,
  // with the stages' linearisation (no trigonometry, small vectors in
  // registers). Stage i's input increment is at du + i * du_stride; its u
  // rows go to out + i * out_stride, then stage_terms(i, du_i or null, row).
  template <bool kDirection, bool kStateTime, typename StageTerms>
  void sweep(const double* du, int du_stride, const double* dx0, double ddtau, double* out,
             int out_stride, const StageTerms& stage_terms) {
    const double dtau = dtau_;
    const double zero_u[nu] = {};
    double dx[nx];
    for (int k = 0; k < nx; ++k) dx[k] = kStateTime ? dx0[k] : 0.0;
    for (int i = 0; i < n_; ++i) {
      const Stage& s = stages_[i];
      const double* dui = kDirection ? du + i * du_stride : zero_u;
      double step[nx];
      ocp_.df(s, dx, dui, step);
      for (int k = 0; k < nx; ++k) {
        dxs_[i][k] = dx[k];
        dx[k] += dtau * step[k] + (kStateTime ? ddtau * s.f(k) : 0.0);
      }
    }
    double dlmd[nx];
    ocp_.dphix(dx, dlmd);
    for (int i = n_ - 1; i >= 0; --i) {
      const Stage& s = stages_[i];
      const double* dui = kDirection ? du + i * du_stride : zero_u;
      double* r = out + i * out_stride;
      ocp_.dhu(s, dxs_[i].data(), dui, dlmd, r);
      stage_terms(i, kDirection ? dui : nullptr, r);
      double step[nx];
      ocp_.dhx(s, dxs_[i].data(), dui, dlmd, step);
      for (int k = 0; k < nx; ++k) {
        dlmd[k] += dtau * step[k] + (kStateTime ? ddtau * s.hx(k) : 0.0);
      }
    }
  }

  // 1/a, or 0 where that is not a usable number (branch-free: vectorises).
  static double invert(double a) {
    const double inv = 1.0 / a;
    return std::abs(inv) < 1e300 ? inv : 0.0;  // false for inf and NaN
  }

  // out = sol + step * dir, except that no dummy input v_j or multiplier mu_j
  // falls below kKeep times its value (both start positive): a sign change
  // would land on the stationary point with mu < 0, which holds an input on
  // its bound instead of releasing it (fraction to the boundary, as in
  // interior-point methods). out may be sol.
  void advance(const double* sol, const double* dir, double step, double* out) const {
    for (int i = 0; i < n_; ++i) {
      const int base = i * nw;
      for (int k = 0; k < nu; ++k) out[base + k] = sol[base + k] + step * dir[base + k];
      for (int k = nu; k < nw; ++k) {
        const double old = sol[base + k];
        out[base + k] = std::max(old + step * dir[base + k], kKeep * old);
      }
    }
  }
  static constexpr double kKeep = 0.1;

  // Puts each (u_j - ubar_j, v_j) back on its circle of radius rho_j along its
  // ray: the Euler step of the continuation leaves the circle by O(dt^2) where
  // a bound becomes active, which would command slightly outside the bound.
  void project_bounds(double* sol) const {
    for (int i = 0; i < n_; ++i) {
      double* w = sol + i * nw;
      for (int j = 0; j < nb; ++j) {
        const int k = Ocp::bounded[j];
        const double du = w[k] - ubar_[j];
        const double radius = std::sqrt(du * du + w[nu + j] * w[nu + j]);
        // At the degenerate origin, or if not finite, leave it as it is.
        const double scale = radius > 0 && radius < 1e300 ? rho_[j] / radius : 1.0;
        w[k] = ubar_[j] + scale * du;
        w[nu + j] *= scale;
      }
    }
  }

  static bool all_finite(const std::vector<double>& v) {
    return detail::all_finite(v.data(), static_cast<int>(v.size()));
  }

  Ocp ocp_;
  CgmresSettings s_;
  int n_;
  int dim_;
  int reduced_dim_;
  double dtau_ = 0;  // dtau of the linearisation in stages_
  double ubar_[nb];
  double rho_[nb];
  std::vector<Stage> stages_;                // linearisation point of the update
  std::vector<Stage> scratch_stages_;        // trial points (line search, finite differences)
  std::vector<std::array<double, nx>> dxs_;  // state tangents of one sweep
  std::vector<Elimination> elim_;            // bound rows eliminated at the linearisation
  std::vector<double> sol_, udot_, f_, f1_, trial_, delta_, expanded_, product_;  // full
  std::vector<double> du_;  // reduced: GMRES solution, warm start

  Gmres gmres_;
};

}  // namespace quadtrack::control::detail
