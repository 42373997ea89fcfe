// The controller's tick: the dt it integrates (first, stalled, short, backwards),
// what reset() forgets, the TPC's shift limits and its integral on the ground,
// and how a solver or convergence fault latches and clears. Seeded faults of
// tools/mutants.txt (controller-*, tpc-*, convergence-*) are killed here.
#include <catch2/catch.hpp>
#include <memory>

#include "quadtrack/control/constant_velocity_reference.hpp"
#include "quadtrack/control/controller.hpp"
#include "quadtrack/control/tpc.hpp"

using namespace quadtrack;
using namespace quadtrack::control;

namespace {

// TPC as a pure integrator on x (K_I = 1 /s, no K_P, no clamp), so the x
// integral after a tick is the sum of dt * e_x over the ticks: it shows the
// dt the controller used.
ControllerSettings integrating_settings() {
  ControllerSettings settings;
  settings.rate_hz = 100.0;  // nominal dt 0.01 s, clamped to 0.1 s
  settings.tpc.enabled = true;
  settings.tpc.integral = IntegralForm::kContinuous;
  settings.tpc.gains = {{{0.0, 1.0}, {0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}}};
  settings.tpc.max_shift_m = 100.0;
  return settings;
}

// Hovering at (0, 0, 1) with the hold target 1 m ahead in x: e_x = 1 m.
ControllerInput at(double t) {
  ControllerInput in;
  in.t_s = t;
  in.has_pose = true;
  in.pose = {t, 0.0, 0.0, 1.0, 0.0};
  in.has_velocity = true;
  in.velocity = {t, 0.0, 0.0};
  in.hold = true;
  in.hold_target = Target(1.0, 0.0, 1.0, 0.0);
  return in;
}

double integral_x_after(Controller& controller, double t) {
  ControllerOutput out;
  controller.update(at(t), out);
  INFO("t = " << t << ": " << to_string(out.result));
  CHECK(out.estimate_status == estimation::EstimateStatus::kOk);
  CHECK(out.tpc.reset == false);
  return out.tpc.integral(0);
}

std::unique_ptr<Reference> standing_still() {
  return std::make_unique<ConstantVelocityReference>(Target(0.0, 0.0, 1.0, 0.0), Target::Zero());
}

}  // namespace

TEST_CASE("the first tick integrates the nominal period and a stalled tick at most 10 of them") {
  Controller controller(integrating_settings(), standing_still());
  ControllerOutput first;
  controller.update(at(0.0), first);
  CHECK(first.tpc.integral(0) == Approx(0.01));  // 1 m * 0.01 s
  // A 10 s stall: the step is bounded to 0.1 s.
  CHECK(integral_x_after(controller, 10.0) == Approx(0.01 + 0.1));
}

TEST_CASE("a tick period shorter than nominal is integrated as measured") {
  Controller controller(integrating_settings(), standing_still());
  ControllerOutput first;
  controller.update(at(0.0), first);
  CHECK(integral_x_after(controller, 0.004) == Approx(0.01 + 0.004));
  CHECK(integral_x_after(controller, 0.019) == Approx(0.01 + 0.004 + 0.015));
}

TEST_CASE("time going backwards integrates nothing") {
  Controller controller(integrating_settings(), standing_still());
  ControllerOutput first;
  controller.update(at(1.0), first);
  CHECK(integral_x_after(controller, 0.5) == Approx(0.01));
}

TEST_CASE("reset forgets the last tick time: the next tick integrates the nominal period") {
  Controller controller(integrating_settings(), standing_still());
  ControllerOutput out;
  controller.update(at(0.0), out);
  controller.update(at(0.01), out);
  controller.reset();
  controller.update(at(5.0), out);
  CHECK(out.tpc.integral(0) == Approx(0.01));
}

TEST_CASE("reset clears a latched solver fault") {
  ControllerSettings settings;
  settings.estimator.jump_gate.enabled = false;  // the absurd pose first, then sane ones
  Controller controller(settings, standing_still());
  // An absurd (finite) state faults every continuation step and latches.
  ControllerInput absurd = at(0.0);
  absurd.hold = false;
  ControllerOutput out;
  for (int k = 0; k < 4; ++k) {
    absurd.t_s = absurd.pose.t_s = absurd.velocity.t_s = k * 0.01;
    absurd.pose.x = 1e300;
    absurd.velocity.vx_V = 1e300;
    controller.update(absurd, out);
  }
  REQUIRE(out.result == ControlResult::kSolverFault);
  // Without reset the next sane tick (a cold start) stays in the fault ...
  {
    Controller latched(settings, standing_still());
    ControllerOutput o;
    for (int k = 0; k < 4; ++k) {
      absurd.t_s = absurd.pose.t_s = absurd.velocity.t_s = k * 0.01;
      latched.update(absurd, o);
    }
    ControllerInput sane = at(0.04);
    sane.hold = false;
    latched.update(sane, o);
    CHECK(o.result == ControlResult::kSolverFault);
  }
  // ... and after reset it flies.
  controller.reset();
  ControllerInput sane = at(0.04);
  sane.hold = false;
  controller.update(sane, out);
  CHECK(out.result == ControlResult::kOk);
  CHECK(out.mode == ControlMode::kMission);
}

TEST_CASE("the yaw shift is clamped to the radian limit and the positions to the metre limit") {
  TpcSettings settings;
  settings.gains = {{{1.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}, {1.0, 0.0}}};
  settings.max_shift_m = 1.0;
  settings.max_shift_rad = 0.5;
  TargetPositionControl tpc(settings);
  TpcInput in;
  in.reference.w = Target(0.8, 0.0, 0.0, 0.8);  // 0.8 m in x, 0.8 rad in yaw
  TpcOutput out;
  CHECK(tpc.update(in, out) == TpcResult::kClamped);
  CHECK(out.shift(0) == Approx(0.8));  // within 1 m
  CHECK(out.shift(3) == Approx(0.5));  // 0.8 rad clamped to 0.5 rad
  CHECK(out.clamped_mask == 0b1000);
  in.reference.w = Target(-1.5, 0.0, 0.0, -0.3);
  CHECK(tpc.update(in, out) == TpcResult::kClamped);
  CHECK(out.shift(0) == Approx(-1.0));
  CHECK(out.shift(3) == Approx(-0.3));
  CHECK(out.clamped_mask == 0b0001);
}

TEST_CASE("on the ground the TPC does not integrate: take-off starts from a zero integral") {
  Controller controller(integrating_settings(), standing_still());
  ControllerOutput out;
  for (int k = 0; k < 5; ++k) {
    ControllerInput in = at(k * 0.01);
    in.flying = false;
    controller.update(in, out);
    CHECK(out.result == ControlResult::kIdle);
    CHECK(out.tpc.integral.isZero());
  }
  controller.update(at(0.05), out);
  CHECK(out.result == ControlResult::kOk);
  CHECK(out.tpc.integral(0) == Approx(0.01));  // this tick's 0.01 s only
}

namespace {

// Any continuation residual counts as unconverged after 5 ticks; clearing
// takes 1 s at or below 1e-9.
ControllerSettings strict_convergence() {
  ControllerSettings settings;
  settings.convergence.enabled = true;
  settings.convergence.residual_limit = 1e-9;
  settings.convergence.hold_s = 0.05;
  settings.convergence.clear_limit = 1e-9;
  settings.convergence.clear_s = 1.0;
  return settings;
}

// Ticks 0.5 m off the hold target until the controller reports not converged.
double until_not_converged(Controller& controller) {
  ControllerOutput out;
  for (int k = 0; k < 50; ++k) {
    ControllerInput in = at(k * 0.01);
    in.pose.x = 0.5;
    controller.update(in, out);
    if (out.result == ControlResult::kSolverNotConverged) return k * 0.01;
  }
  FAIL("never reported not converged");
  return 0;
}

ControlResult result_at(Controller& controller, double t, bool flying = true,
                        bool has_pose = true) {
  ControllerInput in = at(t);
  in.pose.x = 0.5;
  in.flying = flying;
  in.has_pose = has_pose;
  in.has_velocity = has_pose;
  ControllerOutput out;
  controller.update(in, out);
  return out.result;
}

}  // namespace

TEST_CASE("reset clears a convergence fault") {
  Controller controller(strict_convergence(), standing_still());
  const double t = until_not_converged(controller);
  controller.reset();
  CHECK(result_at(controller, t + 0.01) == ControlResult::kOk);
}

TEST_CASE("a convergence fault does not outlive a landing") {
  Controller controller(strict_convergence(), standing_still());
  const double t = until_not_converged(controller);
  CHECK(result_at(controller, t + 0.01, false) == ControlResult::kIdle);
  CHECK(result_at(controller, t + 0.02) == ControlResult::kOk);
}

TEST_CASE("a brief estimate fault in the air does not clear a convergence fault") {
  Controller controller(strict_convergence(), standing_still());
  const double t = until_not_converged(controller);
  // No pose for 0.3 s (> pose_timeout_s 0.25 s): an estimate fault.
  CHECK(result_at(controller, t + 0.3, true, false) == ControlResult::kEstimateFault);
  CHECK(result_at(controller, t + 0.31) == ControlResult::kSolverNotConverged);
}
