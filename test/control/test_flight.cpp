#include <catch2/catch.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/sim/flight/flight.hpp"

using namespace quadtrack;

namespace {
config::Config preset(const std::string& name) {
  return config::Config::from_file(std::string(QUADTRACK_SOURCE_DIR) + "/config/" + name);
}
}  // namespace

TEST_CASE("quantile is nearest-rank on a sorted copy") {
  CHECK(sim::quantile({}, 0.5) == 0.0);
  CHECK(sim::quantile({3, 1, 2}, 0.5) == 2.0);
  CHECK(sim::quantile({5, 1, 4, 2, 3}, 1.0) == 5.0);
  CHECK(sim::quantile({5, 1, 4, 2, 3}, 0.0) == 1.0);
}

TEST_CASE("summary - JSON line and CSV of a flight") {
  auto cfg = preset("square-tpc.yaml");
  cfg.set("mission.duration_s", "2");
  auto simulator = sim::FlightSimulator::from_config(cfg);
  const auto r = simulator.run();
  REQUIRE(r.rows.size() == 201);  // t = 0 .. 2 s at 100 Hz
  CHECK(r.summary.ticks == 201);
  CHECK(r.summary.duration_s == Approx(2.0));
  double max_d = 0;
  for (const auto& row : r.rows) max_d = std::max(max_d, row.d_m);
  CHECK(r.summary.max_d_m == max_d);
  CHECK(r.summary.final_d_m == r.rows.back().d_m);
  CHECK(r.summary.rms_d_m <= r.summary.max_d_m);
  // The solve-time and residual quantiles are those of the rows the solver
  // produced (their values are compute times: reported, never asserted).
  std::vector<double> solve_us, residual;
  for (const auto& row : r.rows) {
    if (row.nmpc_status != control::NmpcStatus::kOk) continue;
    solve_us.push_back(row.solve_us);
    residual.push_back(row.residual);
  }
  CHECK(solve_us.size() == r.rows.size());
  CHECK(r.summary.solve_us_p50 == sim::quantile(solve_us, 0.5));
  CHECK(r.summary.solve_us_p99 == sim::quantile(solve_us, 0.99));
  CHECK(r.summary.solve_us_max == sim::quantile(solve_us, 1.0));
  CHECK(r.summary.residual_p99 == sim::quantile(residual, 0.99));
  CHECK(r.summary.solve_us_p99 >= r.summary.solve_us_p50);

  const std::string json = sim::to_json(r.summary);
  CHECK(json.front() == '{');
  CHECK(json.back() == '}');
  CHECK(json.find('\n') == std::string::npos);
  for (const char* key : {"\"final_d_m\":", "\"rms_d_m\":", "\"max_d_m\":", "\"max_abs_u\":",
                          "\"solve_us_p50\":", "\"solve_us_p99\":", "\"residual_p99\":"}) {
    CHECK(json.find(key) != std::string::npos);
  }

  std::ostringstream csv;
  sim::write_flight_csv(csv, r.rows);
  std::istringstream lines(csv.str());
  std::string line;
  int n = 0;
  std::getline(lines, line);
  CHECK(line.rfind("t,mission_t,mode", 0) == 0);
  while (std::getline(lines, line)) ++n;
  CHECK(n == 201);
}

TEST_CASE("noisy mocap is reproducible with its seed and still tracks") {
  auto cfg = preset("square-tpc.yaml");
  cfg.set("mission.duration_s", "10");
  cfg.set("plant.position_noise_m", "0.002");
  cfg.set("control.estimator.velocity_source", "mocap");
  cfg.set("sim.flight.navdata_velocity", "false");
  const auto a = sim::FlightSimulator::from_config(cfg).run();
  const auto b = sim::FlightSimulator::from_config(cfg).run();
  CHECK(a.summary.rms_d_m == b.summary.rms_d_m);  // same seed, same flight
  CHECK(a.summary.solver_faults == 0);
  CHECK(a.summary.not_converged_ticks == 0);
  // Against the same flight without noise (measured: max d 0.3487 vs 0.3470 m,
  // RMS d 0.2684 vs 0.2682 m): the Kalman filter keeps the noise out of the
  // tracking; bounds 2% over the clean flight's max and 1% around its RMS.
  auto clean_cfg = preset("square-tpc.yaml");
  clean_cfg.set("mission.duration_s", "10");
  const auto clean = sim::FlightSimulator::from_config(clean_cfg).run();
  INFO("max d " << a.summary.max_d_m << " clean " << clean.summary.max_d_m << "; RMS d "
                << a.summary.rms_d_m << " clean " << clean.summary.rms_d_m);
  CHECK(a.summary.max_d_m < 1.02 * clean.summary.max_d_m);
  CHECK(a.summary.rms_d_m == Approx(clean.summary.rms_d_m).epsilon(0.01));
  cfg.set("plant.noise_seed", "2");
  const auto c = sim::FlightSimulator::from_config(cfg).run();
  CHECK(c.summary.rms_d_m != a.summary.rms_d_m);
}

TEST_CASE("differenced noisy velocity leaves the solver unconverged and the controller says so") {
  // The same noisy flight with the differencing estimator: the residual stays
  // above the convergence limit (measured p50 1.8, limit 0.5), so most ticks
  // are reported as kSolverNotConverged and hover (u = 0) instead of flying a
  // chattering command as "ok".
  auto cfg = preset("square-tpc.yaml");
  cfg.set("mission.duration_s", "10");
  cfg.set("plant.position_noise_m", "0.002");
  cfg.set("sim.flight.navdata_velocity", "false");
  cfg.set("control.estimator.type", "differencing");
  const auto r = sim::FlightSimulator::from_config(cfg).run();
  INFO("not converged " << r.summary.not_converged_ticks << " of " << r.summary.ticks);
  CHECK(r.summary.not_converged_ticks > r.summary.ticks / 2);
  for (const auto& row : r.rows) {
    if (row.result == control::ControlResult::kSolverNotConverged) CHECK(row.u.isZero());
  }
}

TEST_CASE("a mismatched plant (input lag - delay) is still flown without faults") {
  auto cfg = preset("square-tpc.yaml");
  cfg.set("plant.input_lag_s", "0.1");
  cfg.set("plant.actuation_delay_s", "0.05");
  const auto r = sim::FlightSimulator::from_config(cfg).run();
  INFO("RMS d " << r.summary.rms_d_m << ", max d " << r.summary.max_d_m);
  CHECK(r.summary.solver_faults == 0);
  CHECK(r.summary.not_converged_ticks == 0);
  // Measured max d 0.361 m, RMS d 0.2285 m (0.347 and 0.2267 without the
  // mismatch): bounds 5% and 2% around them.
  CHECK(r.summary.max_d_m == Approx(0.361).epsilon(0.05));
  CHECK(r.summary.rms_d_m == Approx(0.2285).epsilon(0.02));
  CHECK(r.summary.max_abs_u <= 1.0 + 1e-3);
}

TEST_CASE("every preset loads with no unknown key") {
  for (const char* name :
       {"default.yaml", "ramp.yaml", "ramp-tpc.yaml", "square.yaml", "square-tpc.yaml"}) {
    INFO(name);
    const auto cfg = preset(name);
    const auto simulator = sim::FlightSimulator::from_config(cfg);
    CHECK_NOTHROW(cfg.reject_unknown({"control", "mission", "model", "plant", "sim.flight"}));
  }
  auto cfg = preset("ramp.yaml");
  cfg.set("mission.ramp.velocty", "[1, 0, 0]");
  const auto simulator = sim::FlightSimulator::from_config(cfg);
  CHECK_THROWS_WITH(cfg.reject_unknown({"control", "mission", "model", "plant", "sim.flight"}),
                    Catch::Contains("mission.ramp.velocty"));
}
