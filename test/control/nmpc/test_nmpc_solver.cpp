// The solver in closed loop on the simulated plant, and its fault handling.
#include <catch2/catch.hpp>
#include <cmath>
#include <functional>
#include <limits>

#include "quadtrack/control/nmpc/nmpc_solver.hpp"
#include "quadtrack/plant/plant.hpp"

using namespace quadtrack;
using control::NmpcInput;
using control::NmpcOutput;
using control::NmpcSettings;
using control::NmpcSolver;
using control::NmpcStatus;
using model::State;

namespace {

constexpr double kDt = 0.01;  // the 100 Hz control loop

State hover(double x, double y, double z) {
  State s = State::Zero();
  s << x, y, z, 0, 0, 0;
  return s;
}

struct FlightSummary {
  double max_abs_u = 0;
  double max_residual = 0;
  double final_distance = 0;
  double final_speed = 0;
  int faults = 0;
};

// Initializes at t = 0 and flies `seconds` towards a fixed target.
FlightSummary fly(const NmpcSettings& settings, const State& start, const State& target,
                  double seconds) {
  NmpcSolver solver(settings);
  plant::Plant plant(plant::PlantSettings{}, start);
  NmpcInput in;
  NmpcOutput out;
  in.x = start;
  in.x_des = target;
  FlightSummary summary;
  REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
  summary.max_abs_u = out.u.cwiseAbs().maxCoeff();
  const int ticks = static_cast<int>(seconds / kDt);
  for (int k = 0; k < ticks; ++k) {
    in.t = k * kDt;
    in.dt = kDt;
    in.x = plant.state();
    if (solver.update(in, out) != NmpcStatus::kOk) ++summary.faults;
    summary.max_abs_u = std::max(summary.max_abs_u, out.u.cwiseAbs().maxCoeff());
    // Every stage of the plan respects the bounds, not just the command.
    for (int i = 0; i < settings.steps; ++i) {
      summary.max_abs_u = std::max(summary.max_abs_u, solver.input(i).cwiseAbs().maxCoeff());
    }
    summary.max_residual = std::max(summary.max_residual, out.residual_norm);
    plant.step(out.u, kDt);
  }
  summary.final_distance = (plant.state().head<3>() - target.head<3>()).norm();
  summary.final_speed = plant.state().tail<2>().norm();
  return summary;
}

}  // namespace

TEST_CASE("cold start at the hover target commands nothing and stays converged") {
  const auto s = fly(NmpcSettings{}, hover(0, 0, 1.5), hover(0, 0, 1.5), 3.0);
  CHECK(s.faults == 0);
  CHECK(s.max_abs_u < 1e-9);
  CHECK(s.max_residual < 1e-9);
  CHECK(s.final_distance < 1e-9);
}

TEST_CASE("cold start from a 1 m offset stays within the bounds and converges") {
  for (const auto jacobian :
       {control::NmpcJacobian::kAnalytic, control::NmpcJacobian::kFiniteDifference}) {
    for (const int steps : {10, 20, 50}) {
      NmpcSettings settings;
      settings.jacobian = jacobian;
      settings.steps = steps;
      INFO("N = " << steps << ", finite differences: "
                  << (jacobian == control::NmpcJacobian::kFiniteDifference));
      // 1 m along x, then 1 m along every position axis with a yaw error. The
      // closed loop settles like a PT1 of T ~ 3.7 s (ramp lag 0.74 m at 0.2 m/s):
      // after 30 s about 3e-4 of the offset is left.
      const auto a = fly(settings, hover(0, 0, 1.5), hover(1, 0, 1.5), 30.0);
      CHECK(a.faults == 0);
      CHECK(a.max_abs_u <= 1.0 + 1e-3);
      CHECK(a.max_residual < 0.1);
      CHECK(a.final_distance < 0.01);
      CHECK(a.final_speed < 0.01);
      State start = hover(-1, 1, 0.5);
      start(model::kPsi) = 1.0;
      const auto b = fly(settings, start, hover(0, 0, 1.5), 30.0);
      CHECK(b.faults == 0);
      CHECK(b.max_abs_u <= 1.0 + 1e-3);
      CHECK(b.final_distance < 0.01);
    }
  }
}

TEST_CASE("a large step drives the inputs onto their bounds - never past them") {
  // 5 m in x and 3 m in z: the unconstrained optimum would ask for |u| > 1.
  const auto s = fly(NmpcSettings{}, hover(0, 0, 0), hover(5, 0, 3), 20.0);
  CHECK(s.faults == 0);
  CHECK(s.max_abs_u > 0.99);         // the bound is reached ...
  CHECK(s.max_abs_u <= 1.0 + 1e-3);  // ... and held
  CHECK(s.final_distance < 0.05);
}

TEST_CASE("Newton-GMRES converges a cold start at the full horizon") {
  NmpcSettings settings;
  NmpcSolver solver(settings);
  NmpcInput in;
  NmpcOutput out;
  in.x = hover(0, 0, 1.5);
  in.x_des = hover(1, -0.5, 1.5);
  in.t = 10.0;  // T(t) = T_f (1 - e^-10): the whole horizon at once
  REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
  CHECK(out.residual_norm <= settings.init_tolerance);
  CHECK(out.iterations >= 2);
  CHECK(out.iterations < settings.init_max_iterations);
  CHECK(solver.horizon() == Approx(settings.horizon_s).epsilon(1e-4));
  // The plan heads for the target: forward, and to the right (negative y).
  CHECK(out.u(model::kUf) > 0.05);
  CHECK(out.u(model::kUs) < -0.02);
  CHECK(out.u.cwiseAbs().maxCoeff() <= 1.0);
}

TEST_CASE("Newton-GMRES cold starts far from the target stay within the bounds") {
  for (const auto jacobian :
       {control::NmpcJacobian::kAnalytic, control::NmpcJacobian::kFiniteDifference}) {
    for (const double offset : {3.0, 10.0}) {
      for (const double t : {0.5, 10.0}) {
        NmpcSettings settings;
        settings.jacobian = jacobian;
        NmpcSolver solver(settings);
        NmpcInput in;
        NmpcOutput out;
        in.x << 0, 0, 1.5, 0.5, 0.3, -0.2;
        in.x_des = hover(offset, -offset, 1.5 + offset / 2);
        in.t = t;
        INFO("offset " << offset << " m, t = " << t << " s, finite differences: "
                       << (jacobian == control::NmpcJacobian::kFiniteDifference));
        REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
        for (int i = 0; i < settings.steps; ++i) {
          CHECK(solver.input(i).cwiseAbs().maxCoeff() <= 1.0 + 1e-9);
        }
        CHECK(out.u(model::kUz) > 0.99);  // climbing 1.5 m or more: on the bound
        // The exact products converge all of these; forward differences not always.
        if (jacobian == control::NmpcJacobian::kAnalytic) CHECK(out.residual_norm < 1e-8);
      }
    }
  }
}

TEST_CASE("update before initialize and after reset commands nothing") {
  NmpcSolver solver(NmpcSettings{});
  NmpcInput in;
  in.x_des = hover(1, 0, 1.5);
  NmpcOutput out;
  CHECK_FALSE(solver.initialized());
  CHECK(solver.update(in, out) == NmpcStatus::kNotInitialized);
  CHECK(out.u == model::Control::Zero());
  REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
  CHECK(solver.initialized());
  in.t = 0.01;
  CHECK(solver.update(in, out) == NmpcStatus::kOk);
  solver.reset();
  CHECK(solver.update(in, out) == NmpcStatus::kNotInitialized);
  CHECK(out.u == model::Control::Zero());
  CHECK(std::string(control::to_string(NmpcStatus::kNotInitialized)) == "not_initialized");
}

TEST_CASE("non-finite inputs are refused without touching the solution") {
  NmpcSolver solver(NmpcSettings{});
  NmpcInput in;
  NmpcOutput out;
  in.x = hover(0, 0, 1.5);
  in.x_des = hover(1, 0, 1.5);
  REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
  for (int k = 1; k <= 300; ++k) {
    in.t = k * kDt;
    REQUIRE(solver.update(in, out) == NmpcStatus::kOk);
  }
  const model::Control before = solver.input(0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  NmpcInput bad = in;
  bad.x(model::kPsi) = nan;
  CHECK(solver.update(bad, out) == NmpcStatus::kInvalidInput);
  CHECK(out.u == model::Control::Zero());
  bad = in;
  bad.x_des(model::kX) = inf;
  CHECK(solver.update(bad, out) == NmpcStatus::kInvalidInput);
  bad = in;
  bad.dt = nan;
  CHECK(solver.update(bad, out) == NmpcStatus::kInvalidInput);
  bad = in;
  bad.t = -inf;
  CHECK(solver.update(bad, out) == NmpcStatus::kInvalidInput);
  CHECK(out.u == model::Control::Zero());
  CHECK(solver.initialized());
  CHECK(solver.input(0) == before);
  // The next good input continues from the same solution.
  in.t += kDt;
  CHECK(solver.update(in, out) == NmpcStatus::kOk);
  CHECK((out.u - before).cwiseAbs().maxCoeff() < 0.01);
  bad.x(model::kZ) = nan;
  CHECK(solver.initialize(bad, out) == NmpcStatus::kInvalidInput);
  CHECK_FALSE(solver.initialized());
}

TEST_CASE("a diverging or non-finite solution is a fault - never a command") {
  NmpcSettings settings;
  NmpcSolver solver(settings);
  NmpcInput in;
  NmpcOutput out;
  in.x = hover(0, 0, 1.5);
  in.x_des = hover(0.5, 0, 1.5);
  REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
  for (int k = 1; k <= 200; ++k) {
    in.t = k * kDt;
    REQUIRE(solver.update(in, out) == NmpcStatus::kOk);
  }
  // A state teleported 1e6 m away: the residual explodes past the threshold.
  NmpcInput jump = in;
  jump.t += kDt;
  jump.x(model::kX) = 1e6;
  CHECK(solver.update(jump, out) == NmpcStatus::kDiverged);
  CHECK(out.residual_norm > settings.divergence_threshold);
  CHECK(out.u == model::Control::Zero());
  CHECK_FALSE(solver.initialized());
  CHECK(solver.update(in, out) == NmpcStatus::kNotInitialized);

  // Finite but huge numbers overflow inside the solver: not finite.
  REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
  in.t += kDt;
  REQUIRE(solver.update(in, out) == NmpcStatus::kOk);
  jump = in;
  jump.t += kDt;
  jump.x(model::kVx) = 1e307;
  CHECK(solver.update(jump, out) == NmpcStatus::kNotFinite);
  CHECK(out.u == model::Control::Zero());
  CHECK_FALSE(solver.initialized());

  // Recovery is a fresh initialize().
  in.t = 0;
  REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
  in.t = kDt;
  CHECK(solver.update(in, out) == NmpcStatus::kOk);
}

TEST_CASE("the divergence threshold is what separates ok from diverged") {
  NmpcSettings settings;
  settings.divergence_threshold = 1e-3;
  NmpcSolver solver(settings);
  NmpcInput in;
  NmpcOutput out;
  in.x = hover(0, 0, 1.5);
  in.x_des = hover(0, 0, 1.5);
  REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
  in.t = kDt;
  REQUIRE(solver.update(in, out) == NmpcStatus::kOk);  // converged: residual 0
  // A 1 m target jump makes the residual about 2 Q T ~ O(1) before the step.
  in.t = 2 * kDt;
  in.x_des = hover(1, 0, 1.5);
  CHECK(solver.update(in, out) == NmpcStatus::kDiverged);
  CHECK(out.residual_norm > 1e-3);
  CHECK(out.u == model::Control::Zero());
}

TEST_CASE("both Jacobian modes fly the same closed loop") {
  NmpcSettings analytic;
  NmpcSettings fd = analytic;
  fd.jacobian = control::NmpcJacobian::kFiniteDifference;
  NmpcSolver a(analytic), b(fd);
  plant::Plant plant(plant::PlantSettings{}, hover(0, 0, 1.5));
  NmpcInput in;
  NmpcOutput oa, ob;
  in.x = plant.state();
  in.x_des = hover(1, 1, 1.0);
  REQUIRE(a.initialize(in, oa) == NmpcStatus::kOk);
  REQUIRE(b.initialize(in, ob) == NmpcStatus::kOk);
  double worst = 0;
  for (int k = 0; k < 500; ++k) {
    in.t = k * kDt;
    in.x = plant.state();
    REQUIRE(a.update(in, oa) == NmpcStatus::kOk);
    REQUIRE(b.update(in, ob) == NmpcStatus::kOk);
    worst = std::max(worst, (oa.u - ob.u).cwiseAbs().maxCoeff());
    plant.step(oa.u, kDt);
  }
  CHECK(worst < 1e-4);
  CHECK(worst > 0);  // they are different computations
}

namespace {

constexpr double kV0 = 0.2;  // m/s, the ramp speed of eq. (9)

// The steady input that holds kV0 forward against the drag: 0.5092 * 0.2 / 1.458.
model::Control steady_input() {
  const model::ModelParameters m;
  model::Control u = model::Control::Zero();
  u(model::kUf) = -m.velocity_damping * kV0 / m.velocity_gain;
  return u;
}

// Flies 20 s at a velocity target of kV0 with the position weights of x and y
// off (a pure speed target); returns the final forward-speed error.
double speed_error(const model::Control& u_ref) {
  NmpcSettings settings;
  settings.q[model::kX] = 0;
  settings.q[model::kY] = 0;
  // The bounds' barrier -r_d v biases u by O(r_d): 1.4e-4 m/s of speed at the
  // default r_d = 0.01, 1.4e-6 m/s at this one.
  settings.dummy_weight = 1e-4;
  NmpcSolver solver(settings);
  plant::Plant plant(plant::PlantSettings{}, hover(0, 0, 1.5));
  NmpcInput in;
  NmpcOutput out;
  in.x = plant.state();
  in.x_des = hover(0, 0, 1.5);
  in.x_des(model::kVx) = kV0;
  in.u_ref = u_ref;
  REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
  for (int k = 0; k < 2000; ++k) {
    in.t = k * kDt;
    in.x = plant.state();
    REQUIRE(solver.update(in, out) == NmpcStatus::kOk);
    plant.step(out.u, kDt);
  }
  return kV0 - plant.state()(model::kVx);
}

}  // namespace

TEST_CASE("u_ref is the input the cost pulls towards: the steady input leaves no speed lag") {
  // With u_ref = 0 the cost (v - v0)^2 q + u^2 r settles below v0; with the
  // steady input as u_ref, v = v0, u = u_ref is the optimum and the loop holds it.
  const double without = speed_error(model::Control::Zero());
  const double with = speed_error(steady_input());
  INFO("speed error without u_ref " << without << " m/s, with " << with << " m/s");
  CHECK(without > 0.01);
  CHECK(std::abs(with) < 1e-5);
}

TEST_CASE("both Jacobian modes fly the same ramp with a nonzero u_ref") {
  NmpcSettings analytic;
  NmpcSettings fd = analytic;
  fd.jacobian = control::NmpcJacobian::kFiniteDifference;
  NmpcSolver a(analytic), b(fd);
  plant::Plant plant(plant::PlantSettings{}, hover(0, 0, 1.5));
  NmpcInput in;
  NmpcOutput oa, ob;
  in.x = plant.state();
  in.x_des = hover(0, 0, 1.5);
  in.u_ref = steady_input();
  in.u_ref(model::kUpsi) = 0.1;  // a yaw-rate reference as well: every input's row is exercised
  REQUIRE(a.initialize(in, oa) == NmpcStatus::kOk);
  REQUIRE(b.initialize(in, ob) == NmpcStatus::kOk);
  double worst = 0;
  for (int k = 0; k < 500; ++k) {
    in.t = k * kDt;
    in.x = plant.state();
    in.x_des(model::kX) = kV0 * in.t;  // the ramp, with its velocity target
    in.x_des(model::kVx) = kV0;
    REQUIRE(a.update(in, oa) == NmpcStatus::kOk);
    REQUIRE(b.update(in, ob) == NmpcStatus::kOk);
    worst = std::max(worst, (oa.u - ob.u).cwiseAbs().maxCoeff());
    plant.step(oa.u, kDt);
  }
  CHECK(worst < 1e-4);
  CHECK(worst > 0);
  CHECK(oa.u(model::kUf) > 0.05);  // u_ref acts: near the steady input, not 0
}

TEST_CASE("a non-finite u_ref or target rate is refused") {
  const auto poison_u_ref = [](NmpcInput& in, double value) { in.u_ref(model::kUz) = value; };
  const auto poison_rate = [](NmpcInput& in, double value) { in.x_des_rate(model::kX) = value; };
  for (const auto& poison : {std::function<void(NmpcInput&, double)>(poison_u_ref),
                             std::function<void(NmpcInput&, double)>(poison_rate)}) {
    NmpcSolver solver(NmpcSettings{});
    NmpcInput in;
    NmpcOutput out;
    in.x = hover(0, 0, 1.5);
    in.x_des = hover(1, 0, 1.5);
    poison(in, std::numeric_limits<double>::quiet_NaN());
    CHECK(solver.initialize(in, out) == NmpcStatus::kInvalidInput);
    poison(in, 0.0);
    REQUIRE(solver.initialize(in, out) == NmpcStatus::kOk);
    poison(in, std::numeric_limits<double>::infinity());
    in.t = kDt;
    CHECK(solver.update(in, out) == NmpcStatus::kInvalidInput);
    CHECK(out.u == model::Control::Zero());
    CHECK(solver.initialized());
  }
}

TEST_CASE("a moving target pulls the predicted path along the horizon") {
  // Same state and start target; a target moving along +x makes the solver
  // accelerate harder forward than a still one.
  NmpcSettings settings;
  NmpcSolver still(settings), moving(settings);
  NmpcInput in;
  NmpcOutput out_still, out_moving;
  in.x = hover(0, 0, 1.5);
  in.x_des = hover(0, 0, 1.5);
  in.t = 5.0;  // the horizon has (nearly) its full length
  REQUIRE(still.initialize(in, out_still) == NmpcStatus::kOk);
  in.x_des_rate(model::kX) = 0.2;
  REQUIRE(moving.initialize(in, out_moving) == NmpcStatus::kOk);
  CHECK(out_still.u(model::kUf) == Approx(0.0).margin(1e-6));
  CHECK(out_moving.u(model::kUf) > 0.01);
  CHECK(std::abs(out_moving.u(model::kUs)) < 1e-6);
}
