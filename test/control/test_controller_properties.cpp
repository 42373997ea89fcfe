// Property tests of Controller::update: whatever the state, the reference and
// the faults, the command is finite and inside [-1, 1], and a tick that is not
// kOk commands u = 0. Seeded random cases (support/property.hpp: a fixed
// default seed, QUADTRACK_PROPERTY_SEED and QUADTRACK_PROPERTY_CASES to try
// others); a failure names the case's seed and how to rerun it alone.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "quadtrack/control/controller.hpp"
#include "quadtrack/control/mission.hpp"
#include "quadtrack/plant/plant.hpp"
#include "support/property.hpp"

using namespace quadtrack;
using namespace quadtrack::control;
using model::State;
using quadtrack::test::Draw;

namespace {

constexpr double kBoundSlack = 1e-12;  // the projection on the bound circle rounds

// A value of magnitude up to `scale`, with probability p_bad a bad one.
double wild(Draw& d, double scale, double p_bad) {
  return d.chance(p_bad) ? d.bad_number() : d.uniform(-scale, scale);
}

// Any yaw branch: near +-pi (the wrap), or many turns away.
double yaw(Draw& d) {
  switch (d.integer(0, 2)) {
    case 0:
      return std::numbers::pi * (d.chance(0.5) ? 1 : -1) + d.uniform(-0.05, 0.05);
    case 1:
      return d.uniform(-100.0, 100.0);
    default:
      return d.uniform(-std::numbers::pi, std::numbers::pi);
  }
}

ControllerSettings random_settings(Draw& d) {
  ControllerSettings s;
  s.estimator.type =
      d.chance(0.5) ? estimation::EstimatorType::kKalman : estimation::EstimatorType::kDifferencing;
  s.feedforward_velocity = d.chance(0.5);
  s.feedforward_input = d.chance(0.5);
  s.feedforward_target_motion = d.chance(0.3);
  s.preview = d.chance(0.5);
  s.tpc.enabled = d.chance(0.7);
  s.convergence.enabled = d.chance(0.8);
  s.nmpc.steps = d.chance(0.7) ? 20 : d.integer(5, 30);
  // Capped iterations: one GMRES iteration per update, one Newton step at a cold start.
  s.nmpc.gmres_iterations = d.chance(0.3) ? 1 : d.integer(2, 5);
  if (d.chance(0.3)) {
    s.nmpc.init_max_iterations = 1;
    s.nmpc.init_gmres_iterations = d.integer(1, 4);
  }
  return s;
}

MissionSettings random_mission(Draw& d) {
  MissionSettings m;
  const double reach = d.chance(0.2) ? 1e4 : 5.0;  // far from where the vehicle is
  switch (d.integer(0, 3)) {
    case 0:
      m.type = MissionType::kHover;
      m.hover = {d.uniform(-reach, reach), d.uniform(-reach, reach), d.uniform(-reach, reach),
                 yaw(d)};
      break;
    case 1:
      m.type = MissionType::kRamp;
      m.ramp_start = {d.uniform(-reach, reach), d.uniform(-reach, reach), d.uniform(0, 3), yaw(d)};
      m.ramp_velocity = {d.uniform(-10, 10), d.uniform(-10, 10), d.uniform(-2, 2),
                         d.uniform(-3, 3)};
      break;
    case 2:
      m.type = MissionType::kSquare;
      m.square_side_m = d.uniform(0.01, 20);
      m.square_speed_mps = d.uniform(0.01, 10);
      m.square_altitude_m = d.uniform(-1, 10);
      m.square_x0 = d.uniform(-reach, reach);
      m.square_y0 = d.uniform(-reach, reach);
      m.square_yaw_rad = yaw(d);
      m.square_clockwise = d.chance(0.5);
      m.square_laps = d.integer(0, 3);
      break;
    default:
      m.type = MissionType::kWaypoints;
      m.waypoints.clear();
      for (int i = d.integer(1, 6); i > 0; --i)
        m.waypoints.push_back(
            {d.uniform(-reach, reach), d.uniform(-reach, reach), d.uniform(-1, 5), yaw(d)});
      m.waypoints_speed_mps = d.uniform(0.01, 10);
      m.waypoints_loop = d.chance(0.5);
      break;
  }
  return m;
}

State random_state(Draw& d) {
  const double reach = d.chance(0.2) ? 1e3 : 5.0;
  const double speed = d.chance(0.3) ? 50.0 : 2.0;  // large velocities too
  return State(d.uniform(-reach, reach), d.uniform(-reach, reach), d.uniform(-2, reach), yaw(d),
               d.uniform(-speed, speed), d.uniform(-speed, speed));
}

// The next tick's time: mostly the nominal period; sometimes the same time,
// a step back, a stall (huge), or not a number at all.
double next_time(Draw& d, double t) {
  const double p = d.uniform(0, 1);
  if (p < 0.95) return t + 0.01;
  if (p < 0.965) return t;                        // dt = 0
  if (p < 0.98) return t - d.uniform(0, 1.0);     // dt < 0
  if (p < 0.99) return t + d.uniform(0.1, 5.0);   // a stall
  if (p < 0.995) return t + d.uniform(1e3, 1e9);  // huge
  return d.chance(0.5) ? std::numeric_limits<double>::quiet_NaN()
                       : std::numeric_limits<double>::infinity();
}

struct Violation {
  bool found = false;
  std::string what;
  int ok_ticks = 0;   // ticks that commanded the NMPC's u (kOk)
  int max_ticks = 0;  // of those, with some |u_i| at the bound (>= 0.999)
};

// One case: a random controller and mission, flown for `ticks` ticks against
// the plant from a random state, with random faults on every input.
Violation run_case(std::uint64_t seed, int ticks) {
  Violation v;
  Draw d(seed);
  const ControllerSettings settings = random_settings(d);
  Controller controller(settings, make_reference(random_mission(d)));
  plant::Plant plant(plant::PlantSettings{}, random_state(d));
  const double p_bad = d.chance(0.5) ? 0.005 : 0.05;  // a clean-ish or a hostile case
  const double p_pose = d.uniform(0.7, 1.0);
  controller.start_mission(d.uniform(-5, 5));
  double t = d.uniform(-100, 100);
  bool flying = true, hold = false;
  Target hold_target = Target::Zero();
  ControllerOutput out;
  for (int k = 0; k < ticks; ++k) {
    ControllerInput in;
    in.t_s = t;
    if (d.chance(flying ? 0.005 : 0.1)) flying = !flying;
    if (d.chance(0.03)) {
      hold = !hold;
      hold_target = {wild(d, 10, p_bad), wild(d, 10, p_bad), wild(d, 10, p_bad), yaw(d)};
    }
    in.flying = flying;
    in.hold = hold;
    in.hold_target = hold_target;
    const State& x = plant.state();
    in.has_pose = d.chance(p_pose);
    if (in.has_pose) {
      // Stale, future or duplicated stamps; a jump; non-finite fields.
      const double age = d.chance(0.9) ? 0.0 : d.uniform(-1.0, 5.0);
      in.pose = {t - age, x(0), x(1), x(2), x(3)};
      if (d.chance(0.05)) in.pose.x += d.uniform(-100, 100);
      if (d.chance(p_bad)) in.pose.x = wild(d, 1, 1.0);
      if (d.chance(p_bad)) in.pose.y = wild(d, 1, 1.0);
      if (d.chance(p_bad)) in.pose.z = wild(d, 1, 1.0);
      if (d.chance(p_bad)) in.pose.psi = wild(d, 1, 1.0);
      if (d.chance(p_bad)) in.pose.t_s = wild(d, 1, 1.0);
    }
    in.has_velocity = d.chance(0.5);
    if (in.has_velocity) {
      in.velocity = {t, x(4), x(5)};
      if (d.chance(p_bad)) in.velocity.vx_V = wild(d, 1, 1.0);
      if (d.chance(p_bad)) in.velocity.vy_V = wild(d, 1, 1.0);
      if (d.chance(p_bad)) in.velocity.t_s = wild(d, 100, 0.5);
    }
    const ControlResult result = controller.update(in, out);
    const bool finite = out.u.allFinite();
    const bool bounded = finite && out.u.cwiseAbs().maxCoeff() <= 1.0 + kBoundSlack;
    const bool fault_is_hover = result == ControlResult::kOk || out.u.isZero(0.0);
    if (!finite || !bounded || !fault_is_hover || result != out.result) {
      std::ostringstream s;
      s << "tick " << k << " t " << t << ": u = [" << out.u.transpose() << "], result "
        << to_string(result) << ", mode " << to_string(out.mode) << ", estimate x = ["
        << out.x.transpose() << "], x_des = [" << out.x_des.transpose() << "]";
      v.found = true;
      v.what = s.str();
      return v;
    }
    if (result == ControlResult::kOk) {
      ++v.ok_ticks;
      if (out.u.cwiseAbs().maxCoeff() >= 0.999) ++v.max_ticks;
    }
    if (d.chance(0.01)) plant.reset(random_state(d));  // a kick: far away, fast
    plant.step(out.u, 0.01);
    // After a non-finite tick time the clock goes on from a finite one.
    t = std::isfinite(t) ? next_time(d, t) : d.uniform(-100, 100);
  }
  return v;
}

}  // namespace

TEST_CASE("controller properties: random states - references - faults give finite u in bounds") {
  const std::uint64_t base = quadtrack::test::property_seed();
  const int cases = quadtrack::test::property_cases(1000);
  int failed = 0;
  long ok_ticks = 0, max_ticks = 0;
  const int ticks = 300;
  for (int i = 0; i < cases && failed < 3; ++i) {
    const std::uint64_t seed = quadtrack::test::case_seed(base, i);
    const Violation v = run_case(seed, ticks);
    ok_ticks += v.ok_ticks;
    max_ticks += v.max_ticks;
    if (v.found) {
      ++failed;
      FAIL_CHECK("case " << i << " of base seed " << base << " (case seed " << seed
                         << "; rerun: " << quadtrack::test::rerun_hint(seed) << "): " << v.what);
    }
  }
  WARN(cases << " cases of " << ticks << " ticks (base seed " << base << "): " << ok_ticks
             << " ticks commanded the NMPC's u, " << max_ticks << " of them at a bound");
  CHECK(failed == 0);
  // Not vacuous: most ticks fly the NMPC's command, many of them at the bounds.
  CHECK(ok_ticks > cases * ticks / 3);
  CHECK(max_ticks > ok_ticks / 10);
}
