// The TPC's along-track integral (control.tpc.along_track_ki): a lag along the
// direction of motion is integrated and kept across a corner, where the
// per-channel integrals start again from zero.
#include <catch2/catch.hpp>
#include <cmath>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/tpc.hpp"

using namespace quadtrack;
using namespace quadtrack::control;

namespace {

TpcInput moving(double vx, double vy, int segment, const Target& x) {
  TpcInput in;
  in.reference.w = Target(1.0, 1.0, 1.5, 0.0);
  in.reference.w_dot = Target(vx, vy, 0.0, 0.0);
  in.reference.segment = segment;
  in.x = x;
  in.dt = 0.01;
  return in;
}

}  // namespace

TEST_CASE("tpc along-track: a lag along the motion builds a shift ahead - kept across a corner") {
  TpcSettings s;
  s.gains = {{{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}}};
  s.along_track_ki = 0.5;
  TargetPositionControl tpc(s);
  TpcOutput out;
  // Moving +x at 0.2 m/s, the vehicle 0.1 m behind (and 0.05 m off to the side) for 2 s.
  for (int k = 0; k < 200; ++k) tpc.update(moving(0.2, 0.0, 0, Target(0.9, 1.05, 1.5, 0)), out);
  const double shift = 0.5 * 0.1 * 2.0;  // ki x (0.1 m x 2 s): the side error is not along-track
  CHECK(out.shift(0) == Approx(shift).epsilon(1e-6));
  CHECK(out.shift(1) == Approx(0.0).margin(1e-12));
  // The corner: now moving +y, a new segment. The integral is kept and applied
  // along the new direction of motion.
  tpc.update(moving(0.0, 0.2, 1, Target(1.0, 1.0, 1.5, 0)), out);
  CHECK(out.reset);  // the per-channel integrals did start again
  CHECK(out.shift(0) == Approx(0.0).margin(1e-12));
  CHECK(out.shift(1) == Approx(shift).epsilon(1e-6));
  // Standing still (hover, the end of the mission): no direction, no shift; the integral holds.
  tpc.update(moving(0.0, 0.0, 1, Target(1.0, 1.0, 1.5, 0)), out);
  CHECK(out.shift.head<2>().norm() == Approx(0.0).margin(1e-12));
  CHECK(out.along_track_integral == Approx(0.2).epsilon(1e-6));
  // Not flying: forgotten.
  TpcInput idle = moving(0.2, 0.0, 1, Target(1.0, 1.0, 1.5, 0));
  idle.active = false;
  tpc.update(idle, out);
  CHECK(out.along_track_integral == 0.0);
}

TEST_CASE("tpc along-track: clamped at max_shift_m with the integral frozen - off by default") {
  TpcSettings s;
  s.gains = {{{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}}};
  s.along_track_ki = 2.0;
  s.max_shift_m = 0.3;
  TargetPositionControl tpc(s);
  TpcOutput out;
  for (int k = 0; k < 1000; ++k) tpc.update(moving(0.0, -0.2, 0, Target(1.0, 1.5, 1.5, 0)), out);
  // Frozen at the last step inside the limit (one step is ki e dt = 2 x 0.5 x 0.01 m).
  CHECK(out.shift(1) <= -0.29 + 1e-9);
  CHECK(out.shift(1) >= -0.3 - 1e-9);
  CHECK(std::abs(2.0 * out.along_track_integral) <= 0.3 + 1e-9);
  CHECK(TpcSettings{}.along_track_ki == 0.0);
  const auto c = config::Config::from_string("control: {tpc: {along_track_ki: 0.7}}");
  CHECK(TpcSettings::from_config(c).along_track_ki == 0.7);
  const auto bad = config::Config::from_string("control: {tpc: {along_track_ki: -1}}");
  CHECK_THROWS_WITH(TpcSettings::from_config(bad), Catch::Contains("control.tpc.along_track_ki"));
}
