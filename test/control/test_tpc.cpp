#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/tpc.hpp"

using namespace quadtrack;
using namespace quadtrack::control;

namespace {
TpcInput input(double w_x, double x_x, int segment = 0, double dt = 0.01) {
  TpcInput in;
  in.reference.w = Target(w_x, 0, 1.5, 0);
  in.reference.segment = segment;
  in.x = Target(x_x, 0, 1.5, 0);
  in.dt = dt;
  return in;
}
}  // namespace

TEST_CASE("eq. (15) with a continuous-time integral") {
  TpcSettings s;
  s.gains[0] = {2.0, 0.5};
  TargetPositionControl tpc(s);
  TpcOutput out;
  // Constant error 0.1 m for 100 ticks of 10 ms: integral 0.1 m * 1 s.
  for (int k = 0; k < 100; ++k) tpc.update(input(1.0, 0.9), out);
  CHECK(out.error(0) == Approx(0.1));
  CHECK(out.integral(0) == Approx(0.1));
  CHECK(out.shift(0) == Approx(2.0 * 0.1 + 0.5 * 0.1));
  CHECK(out.x_des(0) == Approx(1.0 + 0.25));
  // z and yaw pass through by default.
  CHECK(out.x_des(2) == 1.5);
  CHECK(out.shift(3) == 0.0);
}

TEST_CASE("eq. (15) with a per-sample integral sums e once per tick") {
  TpcSettings s;
  s.integral = IntegralForm::kPerSample;
  s.gains[0] = {0.0, 0.001};
  TargetPositionControl tpc(s);
  TpcOutput out;
  for (int k = 0; k < 100; ++k) tpc.update(input(1.0, 0.9), out);
  CHECK(out.integral(0) == Approx(10.0));  // 100 * 0.1 m, independent of dt
  CHECK(out.shift(0) == Approx(0.01));
}

TEST_CASE("the shift is clamped and the integrator frozen while clamped") {
  TpcSettings s;
  s.gains[0] = {1.0, 1.0};
  s.max_shift_m = 0.3;
  TargetPositionControl tpc(s);
  TpcOutput out;
  CHECK(tpc.update(input(0.2, 0.0), out) == TpcResult::kOk);  // shift 0.2 + 0.002: inside
  CHECK(out.clamped_mask == 0);
  const double integral_before = out.integral(0);
  for (int k = 0; k < 50; ++k) tpc.update(input(0.5, 0.0), out);  // kp e = 0.5 > 0.3
  CHECK(out.shift(0) == Approx(0.3));
  CHECK(out.clamped_mask == 1);
  CHECK(tpc.update(input(0.5, 0.0), out) == TpcResult::kClamped);
  CHECK(out.integral(0) == Approx(integral_before));  // no windup
  // Back inside: integrating again from where it stopped.
  tpc.update(input(0.1, 0.0), out);
  CHECK(out.clamped_mask == 0);
  CHECK(out.integral(0) == Approx(integral_before + 0.001));
}

TEST_CASE("the integrator resets on a segment change and when not flying") {
  TpcSettings s;
  s.gains[0] = {0.0, 1.0};
  TargetPositionControl tpc(s);
  TpcOutput out;
  for (int k = 0; k < 10; ++k) tpc.update(input(1.0, 0.9, 0), out);
  CHECK(out.integral(0) == Approx(0.01));
  tpc.update(input(1.0, 0.9, 1), out);
  CHECK(out.reset);
  CHECK(out.integral(0) == Approx(0.001));  // restarted, then one tick
  tpc.update(input(1.0, 0.9, 1), out);
  CHECK_FALSE(out.reset);
  TpcInput grounded = input(1.0, 0.9, 1);
  grounded.active = false;
  CHECK(tpc.update(grounded, out) == TpcResult::kInactive);
  CHECK(out.integral(0) == 0.0);
  CHECK(out.shift(0) == 0.0);
  CHECK(out.x_des(0) == 1.0);
  tpc.update(input(1.0, 0.9, 1), out);
  CHECK(out.reset);  // first active tick after the ground starts fresh
}

TEST_CASE("disabled TPC passes w through") {
  TpcSettings s;
  s.enabled = false;
  TargetPositionControl tpc(s);
  TpcOutput out;
  for (int k = 0; k < 10; ++k) CHECK(tpc.update(input(1.0, 0.5), out) == TpcResult::kInactive);
  CHECK(out.x_des(0) == 1.0);
  CHECK(out.shift.isZero());
}

TEST_CASE("yaw error is wrapped and the yaw target is on the measured branch") {
  TpcSettings s;
  TargetPositionControl tpc(s);
  TpcOutput out;
  TpcInput in = input(0, 0);
  in.x(3) = 2 * std::numbers::pi + 3.0;  // unwrapped estimate, just below 3 pi
  in.reference.w(3) = -3.0;              // 0.28 rad further counter-clockwise
  tpc.update(in, out);
  const double expected = 2 * std::numbers::pi - 6.0;  // wrap(-3 - 3)
  CHECK(out.error(3) == Approx(expected));
  CHECK(out.x_des(3) == Approx(in.x(3) + expected));
}

TEST_CASE("TPC settings come from the contract keys") {
  auto cfg = config::Config::from_string(R"(
control:
  tpc:
    enabled: false
    integral: per_sample
    x: {kp: 1.5, ki: 0.3}
    yaw: {kp: 0.5}
    max_shift_m: 0.7
)");
  const auto s = TpcSettings::from_config(cfg, "control.tpc");
  CHECK_FALSE(s.enabled);
  CHECK(s.integral == IntegralForm::kPerSample);
  CHECK(s.gains[0].kp == 1.5);
  CHECK(s.gains[0].ki == 0.3);
  CHECK(s.gains[1].kp == 3.0);  // the paper's y default
  CHECK(s.gains[3].kp == 0.5);
  CHECK(s.max_shift_m == 0.7);
  CHECK(cfg.unread_keys("control.tpc").empty());
  cfg.set("control.tpc.integral", "discrete");
  CHECK_THROWS_WITH(TpcSettings::from_config(cfg, "control.tpc"),
                    Catch::Contains("control.tpc.integral"));
  cfg.set("control.tpc.integral", "continuous");
  cfg.set("control.tpc.y.kp", "-1");
  CHECK_THROWS_WITH(TpcSettings::from_config(cfg, "control.tpc"),
                    Catch::Contains("control.tpc.y.kp") && Catch::Contains("out of range"));
}

TEST_CASE("the yaw channel is clamped in radians and the position channels in metres") {
  TpcSettings s;
  s.gains[0] = {1.0, 0.0};
  s.gains[3] = {1.0, 0.0};
  s.max_shift_m = 1.0;
  s.max_shift_rad = 0.5;
  TargetPositionControl tpc(s);
  TpcOutput out;
  TpcInput in = input(0.7, 0.0);  // e_x = 0.7 m: inside 1 m, beyond 0.5
  in.reference.w(3) = 0.6;        // e_psi = 0.6 rad: beyond 0.5 rad, inside 1
  CHECK(tpc.update(in, out) == TpcResult::kClamped);
  CHECK(out.shift(0) == Approx(0.7));
  CHECK(out.shift(3) == Approx(0.5));
  CHECK(out.clamped_mask == 0b1000);
}
