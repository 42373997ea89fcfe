// The paper's simulated flights, reproduced with the in-process simulator
// (Controller against the RK4 plant, no mismatch, no noise).
#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/nmpc/nmpc_solver.hpp"
#include "quadtrack/sim/flight/flight.hpp"

using namespace quadtrack;

namespace {

constexpr double kV0 = 0.2;  // m/s, eq. (9)

sim::FlightResult fly(const std::string& preset, const std::vector<std::string>& sets = {}) {
  auto cfg = config::Config::from_file(std::string(QUADTRACK_SOURCE_DIR) + "/config/" + preset);
  for (const auto& s : sets) cfg.set_assignment(s);
  auto simulator = sim::FlightSimulator::from_config(cfg);
  cfg.reject_unknown({"control", "mission", "model", "plant", "sim.flight"});
  return simulator.run();
}

double d_at(const sim::FlightResult& r, double t) {
  for (const auto& row : r.rows) {
    if (std::abs(row.t - t) < 1e-6) return row.d_m;
  }
  FAIL("no row at t = " << t);
  return 0;
}

// Steady ramp lag of a forward-Euler NMPC at horizon T_f with N steps.
double ramp_lag(double horizon_s, int steps) {
  const auto r =
      fly("ramp.yaml", {"control.nmpc.horizon_s=" + std::to_string(horizon_s),
                        "control.nmpc.steps=" + std::to_string(steps), "mission.duration_s=40"});
  return d_at(r, 40.0);
}

// The continuous-time steady ramp lag d of OCP (4)-(8) on the x channel at
// psi = 0, where it is linear-quadratic: z = [e, v~] with e = x - x_des (x_des
// held still over the horizon, as the paper), v~ = v - v_des, u~ = u - u_ref,
//   z' = A z + B u~ + c,  cost  int_0^T (q_x e^2 + q_v v~^2 + r u~^2) dt,
// A = [0 1; 0 a], B = [0; b], c the drift the feed-forwards leave. The
// finite-horizon solution is u~(0) = -(b/r) (P(0) z + s(0))_2 with the Riccati
// equation -P' = A'P + PA - P B B' P / r + Q and -s' = (A - B B' P / r)' s + P c
// integrated back from P(T) = 0, s(T) = 0. In steady tracking the vehicle holds
// v0, so u(0) must be the steady input u_ss = -a v0 / b: that fixes d.
double riccati_ramp_lag(double horizon_s, bool feedforward_velocity, bool feedforward_input) {
  const control::NmpcSettings nmpc;  // the weights and model the presets fly
  const double a = nmpc.model.velocity_damping, b = nmpc.model.velocity_gain;
  const double qx = nmpc.q[model::kX], qv = nmpc.q[model::kVx], r = nmpc.r[model::kUf];
  const double u_ss = -a * kV0 / b;
  const Eigen::Matrix2d A{{0, 1}, {0, a}};
  const Eigen::Vector2d B(0, b);
  const Eigen::Matrix2d Q = Eigen::Vector2d(qx, qv).asDiagonal();
  // e' = v = v~ + v_des; v~' = a v~ + b u~ + (a v_des + b u_ref).
  const double v_des = feedforward_velocity ? kV0 : 0.0;
  const double u_ref = feedforward_input ? u_ss : 0.0;
  const Eigen::Vector2d c(v_des, a * v_des + b * u_ref);
  using Pair = std::pair<Eigen::Matrix2d, Eigen::Vector2d>;
  const auto backward = [&](const Pair& ps) {  // -d/dt of (P, s)
    const Eigen::Matrix2d& P = ps.first;
    const Eigen::Matrix2d closed = A - B * B.transpose() * P / r;
    return Pair(A.transpose() * P + P * A - P * B * B.transpose() * P / r + Q,
                closed.transpose() * ps.second + P * c);
  };
  const auto add = [](const Pair& x, const Pair& k, double h) {
    return Pair(x.first + h * k.first, x.second + h * k.second);
  };
  Pair ps(Eigen::Matrix2d::Zero(), Eigen::Vector2d::Zero());
  const int n = 4000;  // RK4 steps backwards in time from T to 0
  const double h = horizon_s / n;
  for (int i = 0; i < n; ++i) {
    const Pair k1 = backward(ps), k2 = backward(add(ps, k1, h / 2));
    const Pair k3 = backward(add(ps, k2, h / 2)), k4 = backward(add(ps, k3, h));
    ps.first += h / 6 * (k1.first + 2 * k2.first + 2 * k3.first + k4.first);
    ps.second += h / 6 * (k1.second + 2 * k2.second + 2 * k3.second + k4.second);
  }
  // u(0) = u_ref - (b/r) (P21 e + P22 v~ + s2) = u_ss with e = -d, v~ = v0 - v_des.
  const Eigen::Matrix2d& P = ps.first;
  const double v_tilde = kV0 - v_des;
  return ((u_ss - u_ref) * r / b + P(1, 1) * v_tilde + ps.second(1)) / P(1, 0);
}

// Eq. (14): the PT1 response to the ramp v0 t.
double pt1_ramp(double t, double T) { return kV0 * t + kV0 * T * (std::exp(-t / T) - 1.0); }

// Eq. (22)-(23): the PT1 with TPC (K_P, K_I continuous) on the ramp.
double tpc_ramp(double t, double T, double kp, double ki) {
  const double r = std::sqrt((kp + 1) * (kp + 1) - 4 * ki * T);
  return kV0 * ((T - T * std::exp(r * t / T)) * std::exp(-t * (kp + r + 1) / (2 * T)) + r * t) / r;
}

template <typename Model>
double rms_x_difference(const sim::FlightResult& r, Model model) {
  double sum = 0;
  for (const auto& row : r.rows) {
    const double e = row.x(model::kX) - model(row.t);
    sum += e * e;
  }
  return std::sqrt(sum / static_cast<double>(r.rows.size()));
}

// Least-squares T of eq. (14) against the simulated x(t): golden-section search.
double fit_pt1(const sim::FlightResult& r) {
  const auto cost = [&](double T) {
    return rms_x_difference(r, [T](double t) { return pt1_ramp(t, T); });
  };
  double a = 0.1, b = 20.0;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 80; ++i) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    (cost(c) < cost(d) ? b : a) = (cost(c) < cost(d) ? d : c);
  }
  return (a + b) / 2;
}

}  // namespace

TEST_CASE("ramp without TPC: d converges to a constant (Fig. 2)") {
  const auto r = fly("ramp.yaml");
  REQUIRE(r.summary.solver_faults == 0);
  double lo = 1e9, hi = 0;
  for (const auto& row : r.rows) {
    if (row.t >= 25.0) {
      lo = std::min(lo, row.d_m);
      hi = std::max(hi, row.d_m);
    }
  }
  INFO("d over [25, 30] s: " << lo << " .. " << hi);
  CHECK(hi - lo < 2e-3);
  CHECK(d_at(r, 30.0) > 0.7);  // a real lag, not zero
  CHECK(r.summary.max_abs_u <= 1.0 + 1e-3);
}

TEST_CASE("the continuous-time ramp lags come from the Riccati solution of the OCP") {
  // The values the scenarios below compare with, computed here from the model
  // and the weights (riccati_ramp_lag); they were quoted to 3 digits.
  CHECK(riccati_ramp_lag(1.0, false, false) == Approx(0.740).margin(0.0005));
  CHECK(riccati_ramp_lag(2.0, false, false) == Approx(0.425).margin(0.0005));
  CHECK(riccati_ramp_lag(1.0, true, false) == Approx(0.249).margin(0.0005));
  CHECK(riccati_ramp_lag(1.0, true, true) == Approx(0.126).margin(0.0005));
}

TEST_CASE("ramp lag approaches the continuous-time OCP's as 1/N (0.740 m - 0.425 m)") {
  // Continuous-time values: the finite-horizon Riccati solution of OCP (4)-(8)
  // on the x channel (riccati_ramp_lag).
  const struct {
    double horizon_s, continuous;
  } cases[] = {{1.0, riccati_ramp_lag(1.0, false, false)},
               {2.0, riccati_ramp_lag(2.0, false, false)}};
  for (const auto& c : cases) {
    const double d10 = ramp_lag(c.horizon_s, 10);
    const double d20 = ramp_lag(c.horizon_s, 20);
    const double d50 = ramp_lag(c.horizon_s, 50);
    INFO("T_f = " << c.horizon_s << ": d(N=10) = " << d10 << ", d(N=20) = " << d20
                  << ", d(N=50) = " << d50);
    CHECK(d50 == Approx(c.continuous).epsilon(0.05));
    const double b10 = d10 - c.continuous, b20 = d20 - c.continuous, b50 = d50 - c.continuous;
    CHECK(b10 > b20);
    CHECK(b20 > b50);
    CHECK(b50 > 0);
    // 1/N: the bias ratio from N = 20 to 50 is 2.5 ideally.
    CHECK(b20 / b50 == Approx(2.5).epsilon(0.2));
  }
}

TEST_CASE("ramp with the paper's TPC follows the PT1 analysis - eq. (22) (Fig. 7)") {
  const auto plain = fly("ramp.yaml");
  const double T = fit_pt1(plain);
  const double pt1_rms = rms_x_difference(plain, [T](double t) { return pt1_ramp(t, T); });
  const auto tpc = fly("ramp-tpc.yaml");  // K_P = 2, K_I = 0.001 /s
  const double tpc_rms =
      rms_x_difference(tpc, [T](double t) { return tpc_ramp(t, T, 2.0, 0.001); });
  const double d0 = d_at(plain, 30.0), d_tpc = d_at(tpc, 30.0);
  const double d_eq22 = kV0 * 30.0 - tpc_ramp(30.0, T, 2.0, 0.001);
  INFO("PT1 fit T = " << T << " s (RMS misfit " << pt1_rms << " m); TPC run vs eq. (22): RMS "
                      << tpc_rms << " m; d0(30) = " << d0 << ", d_tpc(30) = " << d_tpc
                      << ", eq. (22): " << d_eq22 << ", d0/(1+K_P) = " << d0 / 3.0);
  // A PT1's ramp lag is v0 T: the fitted T and the steady lag agree.
  CHECK(T == Approx(d0 / kV0).epsilon(0.05));
  CHECK(pt1_rms < 0.05);  // m, over 0..30 s (the NMPC is second order at the start)
  // Bound: the TPC run stays within 5 cm RMS of eq. (22) over 0..30 s (measured 0.031 m),
  // and its error at 30 s within 5% of eq. (22)'s.
  CHECK(tpc_rms < 0.05);
  CHECK(d_tpc == Approx(d_eq22).epsilon(0.05));
  // K_I = 0.001 /s barely acts in 30 s: the P part alone, d0 / (1 + K_P), explains it.
  CHECK(d_tpc == Approx(d0 / 3.0).epsilon(0.03));
  CHECK(tpc.summary.max_abs_u <= 1.0 + 1e-3);
}

TEST_CASE("ramp with an integral that acts: d(30 s) < 2 cm") {
  const auto continuous = fly("ramp-tpc.yaml", {"control.tpc.x.ki=0.3"});
  INFO("K_I = 0.3 /s: d(30) = " << d_at(continuous, 30.0));
  CHECK(d_at(continuous, 30.0) < 0.02);
  // per_sample at 100 Hz: K_I = 0.003 per tick is the same law as 0.3 /s.
  const auto per_sample =
      fly("ramp-tpc.yaml", {"control.tpc.integral=per_sample", "control.tpc.x.ki=0.003"});
  CHECK(d_at(per_sample, 30.0) == Approx(d_at(continuous, 30.0)).margin(1e-6));
  // The paper's 0.001 read per sample is 0.1 /s: it acts, but not within 30 s.
  const auto paper_per_sample = fly("ramp-tpc.yaml", {"control.tpc.integral=per_sample"});
  const auto point_one = fly("ramp-tpc.yaml", {"control.tpc.x.ki=0.1"});
  INFO("K_I = 0.001 per sample: d(30) = " << d_at(paper_per_sample, 30.0));
  CHECK(d_at(paper_per_sample, 30.0) == Approx(d_at(point_one, 30.0)).margin(1e-6));
  CHECK(d_at(paper_per_sample, 30.0) < 0.5 * d_at(fly("ramp-tpc.yaml"), 30.0));
  // With velocity feed-forward as well.
  const auto ff =
      fly("ramp-tpc.yaml", {"control.tpc.x.ki=0.3", "control.nmpc.feedforward_velocity=true"});
  INFO("K_I = 0.3 /s and feed-forward: d(30) = " << d_at(ff, 30.0));
  CHECK(d_at(ff, 30.0) < 0.02);
  CHECK(ff.summary.max_abs_u <= 1.0 + 1e-3);
}

TEST_CASE("velocity feed-forward alone leaves the control-effort lag (about 0.25 m)") {
  // With v_des = v0 the OCP still trades position error against the input that
  // holds v0 against the drag (u = 0.5092 * 0.2 / 1.458): the continuous-time
  // lag is 0.249 m at T_f = 1 s (a fine discretisation of the same OCP), so
  // feed-forward alone does not reach 2 cm; it needs the integral too.
  const auto ff = fly("ramp.yaml", {"control.nmpc.feedforward_velocity=true",
                                    "control.nmpc.steps=50", "mission.duration_s=40"});
  INFO("feed-forward, N = 50: d(40) = " << d_at(ff, 40.0));
  CHECK(d_at(ff, 40.0) == Approx(riccati_ramp_lag(1.0, true, false)).epsilon(0.05));
}

TEST_CASE("square: TPC halves the RMS tracking error within the input bounds (Figs. 8-10)") {
  const auto plain = fly("square.yaml");
  const auto tpc = fly("square-tpc.yaml");
  INFO("RMS d without TPC " << plain.summary.rms_d_m << " m, with " << tpc.summary.rms_d_m
                            << " m; max |u| " << plain.summary.max_abs_u << ", "
                            << tpc.summary.max_abs_u);
  CHECK(tpc.summary.rms_d_m < 0.5 * plain.summary.rms_d_m);
  for (const auto* r : {&plain, &tpc}) {
    CHECK(r->summary.solver_faults == 0);
    CHECK(r->summary.hover_ticks == 0);
    for (const auto& row : r->rows) REQUIRE(row.u.cwiseAbs().maxCoeff() <= 1.0 + 1e-3);
  }
}

TEST_CASE("velocity and input feed-forward halve the lag but do not reach 2 cm (about 0.126 m)") {
  // u_ref = the steady input of v0 (u_f = 0.5092 * 0.2 / 1.458 = 0.0698) removes
  // the control-effort lag, but the OCP still holds x_des = w(t) still over the
  // horizon while asking for v = v0: it trades the predicted overshoot of w
  // against the speed error. The continuous-time lag of that (the x channel's
  // Riccati solution with the drift v0 over T_f = 1 s) is 0.126 m; 0.127 m at
  // N = 20 and 0.1265 m at N = 50 in forward Euler. A target that moves over
  // the horizon, w + tau dw/dt, removes it (next test).
  const auto velocity_only = fly("ramp.yaml", {"control.nmpc.feedforward_velocity=true"});
  for (const int steps : {20, 50}) {
    const auto r = fly("ramp.yaml", {"control.nmpc.feedforward_velocity=true",
                                     "control.nmpc.feedforward_input=true",
                                     "control.nmpc.steps=" + std::to_string(steps)});
    INFO("both feed-forwards, N = " << steps << ": d(30) = " << d_at(r, 30.0)
                                    << "; velocity only, N = 20: " << d_at(velocity_only, 30.0));
    CHECK(r.summary.solver_faults == 0);
    CHECK(d_at(r, 30.0) == Approx(riccati_ramp_lag(1.0, true, true)).epsilon(0.05));
    CHECK(d_at(r, 30.0) < 0.5 * d_at(velocity_only, 30.0));
    CHECK(r.summary.max_abs_u <= 1.0 + 1e-3);
  }
}

TEST_CASE(
    "full feed-forward (target motion - velocity - input): d(30 s) about 2.5 mm without TPC") {
  // With target(tau) = w + tau dw/dt, v_V = dw/dt and u_ref the steady input,
  // the ramp is followed exactly at zero cost (forward Euler is exact for a
  // constant velocity), so only the transient and the bounds' barrier remain.
  const std::vector<std::string> feedforward{"control.nmpc.feedforward_target_motion=true",
                                             "control.nmpc.feedforward_velocity=true",
                                             "control.nmpc.feedforward_input=true"};
  for (const int steps : {20, 50}) {
    auto overrides = feedforward;
    overrides.push_back("control.nmpc.steps=" + std::to_string(steps));
    const auto r = fly("ramp.yaml", overrides);
    INFO("N = " << steps << ": d(30) = " << d_at(r, 30.0));
    CHECK(r.summary.solver_faults == 0);
    // Measured 2.52 mm (N = 20) and 2.46 mm (N = 50), still converging at 30 s: 20% band.
    CHECK(d_at(r, 30.0) == Approx(0.0025).epsilon(0.2));
    CHECK(r.summary.max_abs_u <= 1.0 + 1e-3);
  }
  // Target motion alone is not enough: the velocity and input costs still fight it.
  const auto motion_only = fly("ramp.yaml", {feedforward[0]});
  CHECK(d_at(motion_only, 30.0) > 0.1);
}
