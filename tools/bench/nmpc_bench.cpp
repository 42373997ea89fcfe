// Per-update time of the CGMRES NMPC in a closed loop on the simulated plant,
// 100 Hz, for N in {10, 20, 50} and k_max in {2, 5}, with both Jacobian-product
// modes, on two targets with a position-only reference (as the paper):
//   square: a = 1.5 m, v0 = 0.2 m/s, z = 1.5 m, from hover at its first corner;
//   ramp:   eq. (9), x_des = [0.2 t, 0, 1.5, 0, 0, 0] from x(0) = 0 (the climb
//           holds u_z on its bound for the first second).
// The first 0.5 s are warm-up and not timed.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "bench.hpp"
#include "quadtrack/control/nmpc/nmpc_solver.hpp"
#include "quadtrack/plant/plant.hpp"

namespace quadtrack::bench {
namespace {

constexpr double kSide = 1.5, kSpeed = 0.2, kAltitude = 1.5, kDt = 0.01;
constexpr int kWarmup = 50, kTimed = 10000;

// Position on the square's perimeter after t seconds at kSpeed.
model::State square_target(double t) {
  const double s = std::fmod(kSpeed * t, 4 * kSide);
  const int side = static_cast<int>(s / kSide);
  const double r = s - side * kSide;
  const double xs[4] = {r, kSide, kSide - r, 0};
  const double ys[4] = {0, r, kSide, kSide - r};
  model::State x = model::State::Zero();
  x(model::kX) = xs[side];
  x(model::kY) = ys[side];
  x(model::kZ) = kAltitude;
  return x;
}

model::State ramp_target(double t) {
  model::State x = model::State::Zero();
  x(model::kX) = kSpeed * t;
  x(model::kZ) = kAltitude;
  return x;
}

using Target = model::State (*)(double);

struct Row {
  Percentiles time_us, residual;
  double max_abs_u = 0;
  int faults = 0;
};

Row run(Target target, const model::State& start, int steps, int kmax,
        control::NmpcJacobian jacobian) {
  control::NmpcSettings settings;
  settings.steps = steps;
  settings.gmres_iterations = kmax;
  settings.jacobian = jacobian;
  control::NmpcSolver solver(settings);
  plant::Plant plant(plant::PlantSettings{}, start);

  control::NmpcInput in;
  control::NmpcOutput out;
  in.x = plant.state();
  in.x_des = target(0);
  solver.initialize(in, out);

  Row row;
  std::vector<double> times, residuals;
  times.reserve(kTimed);
  residuals.reserve(kTimed);
  for (int k = 0; k < kWarmup + kTimed; ++k) {
    in.t = k * kDt;
    in.dt = kDt;
    in.x = plant.state();
    in.x_des = target(in.t);
    if (solver.update(in, out) != control::NmpcStatus::kOk) {
      ++row.faults;
      solver.initialize(in, out);
    }
    if (k >= kWarmup) {
      times.push_back(out.solve_time_us);
      residuals.push_back(out.residual_norm);
      row.max_abs_u = std::max(row.max_abs_u, out.u.cwiseAbs().maxCoeff());
    }
    plant.step(out.u, kDt);
  }
  row.time_us = percentiles(times);
  row.residual = percentiles(residuals);
  return row;
}

void nmpc_bench(std::ostream& out) {
  out << "CGMRES NMPC per update, closed loop on the plant at 100 Hz, " << kTimed
      << " timed updates after " << kWarmup << " warm-up\n";
  char line[200];
  std::snprintf(line, sizeof line, "%-7s %-17s %4s %5s | %9s %9s %9s | %10s %10s | %7s %s\n",
                "target", "jacobian", "N", "k_max", "median_us", "p99_us", "max_us", "res_median",
                "res_p99", "max|u|", "faults");
  out << line;
  const struct {
    const char* name;
    Target target;
    model::State start;
  } scenarios[] = {{"square", square_target, square_target(0)},
                   {"ramp", ramp_target, model::State::Zero()}};
  for (const auto& scenario : scenarios) {
    for (const auto jacobian :
         {control::NmpcJacobian::kAnalytic, control::NmpcJacobian::kFiniteDifference}) {
      for (const int steps : {10, 20, 50}) {
        for (const int kmax : {2, 5}) {
          const Row r = run(scenario.target, scenario.start, steps, kmax, jacobian);
          std::snprintf(
              line, sizeof line,
              "%-7s %-17s %4d %5d | %9.2f %9.2f %9.2f | %10.3g %10.3g | %7.4f %d\n", scenario.name,
              jacobian == control::NmpcJacobian::kAnalytic ? "analytic" : "finite_difference",
              steps, kmax, r.time_us.median, r.time_us.p99, r.time_us.max, r.residual.median,
              r.residual.p99, r.max_abs_u, r.faults);
          out << line << std::flush;
        }
      }
    }
  }
}

const Registration registration("nmpc", nmpc_bench);

}  // namespace
}  // namespace quadtrack::bench
