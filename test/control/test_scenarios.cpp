// The paper's simulated flights, reproduced with the in-process simulator
// (Controller against the RK4 plant, no mismatch, no noise).
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/sim/flight.hpp"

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
  const auto r = fly("ramp.yaml", {"control.nmpc.horizon_s=" + std::to_string(horizon_s),
                                   "control.nmpc.steps=" + std::to_string(steps),
                                   "mission.duration_s=40"});
  return d_at(r, 40.0);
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
  const auto cost = [&](double T) { return rms_x_difference(r, [T](double t) { return pt1_ramp(t, T); }); };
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

TEST_CASE("ramp lag approaches the continuous-time OCP's as 1/N (0.740 m, 0.425 m)") {
  // Continuous-time values: the finite-horizon Riccati solution of OCP (4)-(8)
  // on the x channel (d_inf = (r a v0 / b^2 + P22 v0) / P21 at the horizon's start).
  const struct {
    double horizon_s, continuous;
  } cases[] = {{1.0, 0.740}, {2.0, 0.425}};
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
