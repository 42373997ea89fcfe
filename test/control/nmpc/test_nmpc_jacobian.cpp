// The analytic tangent sweeps against forward differences of the nonlinear
// optimality residual, and the OCP's sparsity patterns against the model.
#include <catch2/catch.hpp>
#include <random>
#include <vector>

#include "quadtrack/control/nmpc/detail/cgmres.hpp"
#include "quadtrack/control/nmpc/detail/quadrotor_ocp.hpp"

using namespace quadtrack;
using control::detail::Cgmres;
using control::detail::CgmresSettings;
using control::detail::QuadrotorOcp;
using X = QuadrotorOcp::X;
using U = QuadrotorOcp::U;

namespace {

QuadrotorOcp make_ocp(const X& qf) {
  X q;
  q << 1, 1, 8, 3, 1.5, 1.5;
  U r;
  r << 1.5, 1.5, 3.0, 3.1;
  return QuadrotorOcp(model::ModelParameters{}, q, r, qf);
}

double max_abs_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}

double max_abs(const std::vector<double>& a) {
  return max_abs_difference(a, std::vector<double>(a.size()));
}

}  // namespace

TEST_CASE("the model's Jacobians stay inside the OCP's sparsity patterns") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> dist(-4.0, 4.0);
  const model::QuadrotorModel m;
  for (int trial = 0; trial < 200; ++trial) {
    model::State x;
    for (int i = 0; i < 6; ++i) x(i) = dist(rng);
    REQUIRE(QuadrotorOcp::StateJacobian::covers(m.state_jacobian(x)));
  }
  REQUIRE(QuadrotorOcp::ControlJacobian::covers(m.control_jacobian()));
}

TEST_CASE("analytic Jacobian-vector products match forward differences of F") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  X qf;
  qf << 1, 2, 3, 4, 5, 6;  // a terminal cost too, so that lambda_N and its tangent are exercised
  CgmresSettings settings;
  settings.steps = 12;
  Cgmres<QuadrotorOcp> c(make_ocp(qf), settings);
  c.ocp().x_des << 1, -2, 1.5, 0.3, 0.1, -0.2;
  c.ocp().u_ref << 0.3, -0.2, 0.1, -0.4;  // the input reference shifts F, not its Jacobian
  const int n = c.dim();
  const double t = 0.7;
  const double dtau = c.horizon(t) / c.steps();
  std::vector<QuadrotorOcp::Stage> scratch(c.steps());

  for (int trial = 0; trial < 20; ++trial) {
    // A random point: inputs, dummies and multipliers of either sign, any yaw.
    for (int i = 0; i < n; ++i) c.solution()[i] = dist(rng);
    X x0;
    for (int i = 0; i < 6; ++i) x0(i) = 3 * dist(rng);
    c.linearize(x0, t);
    const std::vector<double> f0(c.last_residual(), c.last_residual() + n);
    const std::vector<double> sol0(c.solution(), c.solution() + n);

    std::vector<double> direction(n), analytic(n), perturbed(n), fd(n), moved(n);
    for (auto& e : direction) e = dist(rng);
    X dx0;
    for (int i = 0; i < 6; ++i) dx0(i) = dist(rng);
    const double h = 1e-7;
    const auto forward_difference = [&](const double* sol, const X& x, double step) {
      c.residual(sol, x, step, perturbed.data(), scratch.data());
      for (int i = 0; i < n; ++i) fd[i] = (perturbed[i] - f0[i]) / h;
    };

    // Along U.
    c.jacobian_product(direction.data(), analytic.data());
    for (int i = 0; i < n; ++i) moved[i] = sol0[i] + h * direction[i];
    forward_difference(moved.data(), x0, dtau);
    CHECK(max_abs_difference(analytic, fd) < 1e-5 * (1 + max_abs(fd)));

    // Along the initial state.
    c.tangent(nullptr, dx0, 0.0, analytic.data());
    forward_difference(sol0.data(), x0 + h * dx0, dtau);
    CHECK(max_abs_difference(analytic, fd) < 1e-5 * (1 + max_abs(fd)));

    // Along the step length dtau.
    c.tangent(nullptr, X::Zero(), 1.0, analytic.data());
    forward_difference(sol0.data(), x0, dtau + h);
    CHECK(max_abs_difference(analytic, fd) < 1e-5 * (1 + max_abs(fd)));

    // All three at once is the sum (the update's combined product).
    std::vector<double> combined(n), parts(n);
    c.tangent(direction.data(), dx0, 0.5, combined.data());
    c.jacobian_product(direction.data(), parts.data());
    c.tangent(nullptr, dx0, 0.5, analytic.data());
    for (int i = 0; i < n; ++i) parts[i] += analytic[i];
    CHECK(max_abs_difference(combined, parts) < 1e-12 * (1 + max_abs(parts)));
  }
}

TEST_CASE("the condensed operator is the full Jacobian with the bound rows held") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> dist(-1.0, 1.0);
  CgmresSettings settings;
  settings.steps = 8;
  Cgmres<QuadrotorOcp> c(make_ocp(X::Zero()), settings);
  c.ocp().x_des << 0.5, 1, 1.5, -0.4, 0, 0;
  const int n = c.dim();
  const int m = c.reduced_dim();
  REQUIRE(m * 3 == n);
  for (int trial = 0; trial < 10; ++trial) {
    for (int i = 0; i < n; ++i) c.solution()[i] = dist(rng);
    for (int i = 0; i < settings.steps; ++i) {  // v, mu > 0, as the solver keeps them
      for (int j = 4; j < 12; ++j) c.solution()[i * 12 + j] = 0.1 + std::abs(dist(rng));
    }
    X x0;
    for (int i = 0; i < 6; ++i) x0(i) = dist(rng);
    c.linearize(x0, 0.8);
    std::vector<double> du(m), expanded(n), full(n), reduced(m), back(m);
    for (auto& e : du) e = dist(rng);
    c.expand(du.data(), expanded.data());
    c.jacobian_product(expanded.data(), full.data());
    c.reduced_product(du.data(), reduced.data());
    for (int i = 0; i < settings.steps; ++i) {
      for (int k = 0; k < 4; ++k) {
        CHECK(full[i * 12 + k] == Approx(reduced[i * 4 + k]).margin(1e-10));  // u rows
        CHECK(std::abs(full[i * 12 + 4 + k]) < 1e-12);                        // H_v rows held
        CHECK(std::abs(full[i * 12 + 8 + k]) < 1e-12);                        // C rows held
      }
    }
    c.reduce(full.data(), back.data());  // on such a vector, reducing only drops the zero rows
    CHECK(max_abs_difference(back, reduced) < 1e-9 * (1 + max_abs(reduced)));
  }
}

TEST_CASE("the diagonal preconditioner inverts the condensed operator where the horizon is zero") {
  // At T = 0 the stages decouple and F_uu + D is diagonal.
  CgmresSettings settings;
  settings.steps = 5;
  Cgmres<QuadrotorOcp> c(make_ocp(X::Zero()), settings);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> dist(0.2, 0.9);
  for (int i = 0; i < c.dim(); ++i) c.solution()[i] = dist(rng);
  c.linearize(X::Zero(), 0.0);
  const int m = c.reduced_dim();
  std::vector<double> in(m), z(m), back(m);
  for (auto& e : in) e = dist(rng) - 0.5;
  c.precondition(in.data(), z.data());
  c.reduced_product(z.data(), back.data());
  CHECK(max_abs_difference(back, in) < 1e-12);
}
