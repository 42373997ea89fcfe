#include <atomic>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <new>
#include <numbers>
#include <random>
#include <sstream>
#include <string>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/constant_velocity_reference.hpp"
#include "quadtrack/control/controller.hpp"
#include "quadtrack/control/flight_record.hpp"
#include "quadtrack/control/path_reference.hpp"
#include "quadtrack/plant/plant.hpp"
#include "support/allocation_counter.hpp"

using namespace quadtrack;
using namespace quadtrack::control;
using model::State;

namespace {

ControllerInput pose_input(const State& x, double t) {
  ControllerInput in;
  in.t_s = t;
  in.has_pose = true;
  in.pose = {t, x(0), x(1), x(2), x(3)};
  in.has_velocity = true;
  in.velocity = {t, x(4), x(5)};
  return in;
}

// One tick; the returned verdict is the one recorded in the output.
ControllerOutput tick(Controller& controller, const ControllerInput& in) {
  ControllerOutput out;
  const ControlResult result = controller.update(in, out);
  CHECK(result == out.result);
  return out;
}

std::unique_ptr<Reference> square() {
  return std::make_unique<PathReference>(PathReference::square(1.5, 0.2, 1.5, 0, 0, 0, false, 0));
}

}  // namespace

TEST_CASE("Controller::update allocates nothing after construction") {
  ControllerSettings settings;
  Controller controller(settings, square());
  plant::Plant plant(plant::PlantSettings{}, State(0, 0, 1.5, 0, 0, 0));
  const double dt = 0.01;
  int k = 0;
  for (; k < 10; ++k) {  // the cold start and a few updates
    const auto out = tick(controller, pose_input(plant.state(), k * dt));
    plant.step(out.u, dt);
  }
  const long before = quadtrack::test::allocation_count();
  int ok = 0;
  for (; k < 3000; ++k) {  // 30 s: every corner of the square, TPC resets included
    const auto out = tick(controller, pose_input(plant.state(), k * dt));
    ok += out.nmpc_status == NmpcStatus::kOk;
    plant.step(out.u, dt);
  }
  CHECK(quadtrack::test::allocation_count() - before == 0);
  CHECK(ok == 2990);
  // The counter does see allocations (the check above can fail).
  const long counted = quadtrack::test::allocation_count();
  auto probe = std::make_unique<ControllerOutput>();
  CHECK(quadtrack::test::allocation_count() == counted + 1);
}

TEST_CASE("a solver fault gives a hover command and is reported") {
  ControllerSettings settings;
  // Any real residual counts as diverged. (The cold start at T(0) = 0 is
  // trivially converged; the faults come with the growing horizon.)
  settings.nmpc.divergence_threshold = 1e-9;
  Controller controller(settings, square());
  const State x(0.5, 0, 1.0, 0, 0, 0);
  int faults = 0;
  for (int k = 0; k < 100; ++k) {
    const auto out = tick(controller, pose_input(x, k * 0.01));
    CHECK(out.u.isZero());
    if (out.result == ControlResult::kSolverFault) {
      ++faults;
      CHECK(out.mode == ControlMode::kHover);
    }
  }
  // All but the first tick: a fault, then cold starts that do not clear it
  // because the following continuation step faults again.
  CHECK(faults == 99);
}

TEST_CASE("an absurd state is a fault - never a command") {
  ControllerSettings settings;
  settings.estimator.type =
      GENERATE(estimation::EstimatorType::kDifferencing, estimation::EstimatorType::kKalman);
  const bool kalman = settings.estimator.type == estimation::EstimatorType::kKalman;
  INFO(estimation::to_string(settings.estimator.type));
  // The controller's fault handling, not the estimator's: its jump gate would
  // (rightly) refuse the sane poses after the absurd first one.
  settings.estimator.jump_gate.enabled = false;
  Controller controller(settings, square());
  const State x(1e300, 0, 1.0, 0, 1e300, 0);  // finite, so the estimator takes it
  for (int k = 0; k < 5; ++k) {
    const auto out = tick(controller, pose_input(x, k * 0.01));
    INFO("tick " << k << ": " << to_string(out.nmpc_status) << " " << to_string(out.result));
    CHECK(out.u.isZero());
    if (k == 0) continue;  // tick 0 is the cold start at T(0) = 0: trivially converged
    if (kalman) {
      // The filter overflows (kNotFinite: an estimate fault) or hands the solver
      // a state it cannot solve from (a solver fault).
      CHECK(is_fault(out.result));
    } else {
      CHECK(out.mode == ControlMode::kHover);
      CHECK(out.result == ControlResult::kSolverFault);
    }
  }
  // Sane poses again: the first good continuation step clears the fault (a
  // tick later when the last absurd tick was not itself a cold start).
  const State sane(0.5, 0, 1.0, 0, 0, 0);
  ControllerOutput out;
  for (int k = 5; k < 8 && out.result != ControlResult::kOk; ++k) {
    out = tick(controller, pose_input(sane, k * 0.01));
  }
  CHECK(out.result == ControlResult::kOk);
  CHECK(out.mode == ControlMode::kMission);
  CHECK(out.u(model::kUf) < 0);  // back toward the square's corner at x = 0
}

TEST_CASE("a non-finite tick time hovers - and the next finite tick flies again") {
  Controller controller(ControllerSettings{}, square());
  const State x(0.5, 0, 1.0, 0, 0, 0);
  ControllerOutput out;
  for (int k = 0; k < 5; ++k) out = tick(controller, pose_input(x, k * 0.01));
  REQUIRE(out.result == ControlResult::kOk);
  for (const double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    ControllerInput in = pose_input(x, 0.05);
    in.t_s = bad;
    out = tick(controller, in);
    CHECK(out.result == ControlResult::kEstimateFault);
    CHECK(out.mode == ControlMode::kHover);
    CHECK(out.u.isZero());
  }
  for (int k = 5; k < 8 && out.result != ControlResult::kOk; ++k)
    out = tick(controller, pose_input(x, k * 0.01));
  CHECK(out.result == ControlResult::kOk);
  CHECK(out.u.allFinite());
}

TEST_CASE("a stale or missing estimate hovers - not flying is idle") {
  ControllerSettings settings;
  settings.estimator.pose_timeout_s = 0.1;
  Controller controller(settings, square());
  ControllerInput none;
  auto out = tick(controller, none);
  CHECK(out.mode == ControlMode::kHover);
  CHECK(out.result == ControlResult::kEstimateFault);
  CHECK(out.estimate_status == estimation::EstimateStatus::kNoPose);
  const State x(0.2, 0, 1.5, 0, 0, 0);
  out = tick(controller, pose_input(x, 0.01));  // cold start: horizon T(0) = 0
  CHECK(out.mode == ControlMode::kMission);
  CHECK(out.result == ControlResult::kOk);
  CHECK(out.nmpc_status == NmpcStatus::kOk);
  out = tick(controller, pose_input(x, 0.02));
  CHECK(out.nmpc_status == NmpcStatus::kOk);
  CHECK_FALSE(out.u.isZero());
  none.t_s = 0.3;
  out = tick(controller, none);  // no pose for 0.28 s
  CHECK(out.estimate_status == estimation::EstimateStatus::kPoseStale);
  CHECK(out.mode == ControlMode::kHover);
  CHECK(out.u.isZero());
  ControllerInput grounded = pose_input(x, 0.31);
  grounded.flying = false;
  out = tick(controller, grounded);
  CHECK(out.mode == ControlMode::kIdle);
  CHECK(out.result == ControlResult::kIdle);
  CHECK(out.u.isZero());
  // Back in the air: a cold start, then tracking again.
  out = tick(controller, pose_input(x, 0.32));
  CHECK(out.mode == ControlMode::kMission);
  CHECK(out.nmpc_status == NmpcStatus::kOk);
}

TEST_CASE("hold tracks the hold target on its own segment") {
  ControllerSettings settings;
  Controller controller(settings, square());
  ControllerInput in = pose_input(State(0, 0, 1.5, 0, 0, 0), 0.0);
  in.hold = true;
  in.hold_target = Target(1.0, -1.0, 2.0, 0.0);
  tick(controller, in);  // cold start: horizon T(0) = 0
  in.t_s = in.pose.t_s = in.velocity.t_s = 0.01;
  const auto out = tick(controller, in);
  CHECK(out.mode == ControlMode::kHold);
  CHECK(out.reference.segment == -1);
  CHECK(out.reference.w == in.hold_target);
  CHECK(out.d_m == Approx(1.5));  // |(1, -1, 0.5)|
  CHECK(out.u(model::kUf) > 0);   // forward, toward +x
  CHECK(out.u(model::kUs) < 0);   // toward -y
  CHECK(out.u(model::kUz) > 0);   // climb
}

TEST_CASE("velocity feed-forward puts dw/dt in the vehicle frame into x_des") {
  ControllerSettings settings;
  settings.tpc.enabled = false;
  for (const bool feedforward : {false, true}) {
    settings.feedforward_velocity = feedforward;
    Controller controller(settings, std::make_unique<ConstantVelocityReference>(
                                        Target(0, 0, 1.5, 0), Target(0.2, 0.1, 0, 0)));
    // Yawed by +90 degrees: world +x is the vehicle's -y, world +y its +x.
    const State x(0, 0, 1.5, std::numbers::pi / 2, 0, 0);
    tick(controller, pose_input(x, 0.0));
    const auto out = tick(controller, pose_input(x, 0.01));
    CHECK(out.x_des(model::kX) == Approx(0.002));
    if (feedforward) {
      CHECK(out.x_des(model::kVx) == Approx(0.1));
      CHECK(out.x_des(model::kVy) == Approx(-0.2));
    } else {
      CHECK(out.x_des(model::kVx) == 0.0);
      CHECK(out.x_des(model::kVy) == 0.0);
    }
  }
}

TEST_CASE("controller settings read the contract keys and nothing is left unread") {
  auto cfg = config::Config::from_file(std::string(QUADTRACK_SOURCE_DIR) + "/config/default.yaml");
  cfg.set("control.nmpc.feedforward_velocity", "true");
  cfg.set("control.nmpc.feedforward_input", "true");
  cfg.set("control.nmpc.feedforward_target_motion", "true");
  cfg.set("control.nmpc.steps", "30");
  cfg.set("control.tpc.x.ki", "0.3");
  const auto s = ControllerSettings::from_config(cfg, "control");
  CHECK(s.rate_hz == 100.0);
  CHECK(s.feedforward_velocity);
  CHECK(s.feedforward_input);
  CHECK_FALSE(ControllerSettings{}.feedforward_input);  // off unless asked for
  CHECK(s.feedforward_target_motion);
  CHECK_FALSE(ControllerSettings{}.feedforward_target_motion);
  CHECK(s.nmpc.steps == 30);
  CHECK(s.nmpc.horizon_s == 1.0);
  CHECK(s.tpc.gains[0].ki == 0.3);
  CHECK(s.tpc.gains[1].kp == 3.0);
  CHECK(cfg.unread_keys("control").empty());
  cfg.set("control.rate_hz", "0");
  CHECK_THROWS_WITH(ControllerSettings::from_config(cfg, "control"),
                    Catch::Contains("control.rate_hz"));
}

TEST_CASE("a flight-log row has one field per header column") {
  ControllerSettings settings;
  Controller controller(settings, square());
  const auto out = tick(controller, pose_input(State(0.1, 0, 1.4, 0, 0, 0), 0.0));
  char line[kFlightCsvRowMax];
  const std::size_t n = format_flight_csv_row(out, line, sizeof line);
  REQUIRE(n > 0);
  const std::string row(line, n);
  const std::string header = flight_csv_header();
  const auto count = [](const std::string& s) { return std::count(s.begin(), s.end(), ',') + 1; };
  CHECK(count(row) == count(header));
  for (const char* column : {"t,", ",w_x,", ",x_des_x,", ",x,", ",vy,", ",u_f,", ",u_psi,", ",d,",
                             ",solve_us,", ",residual,", ",mode,"}) {
    CHECK(header.find(column) != std::string::npos);
  }
  CHECK(row.rfind("0.0000,0.0000,mission,ok,0,", 0) == 0);
  CHECK(format_flight_csv_row(out, line, 20) == 0);  // too small: refused, not truncated
}

TEST_CASE("an unconverged solver is a fault with hysteresis - then clears") {
  // Differenced velocity from poses that jump 2 cm every tick: the
  // continuation's residual stays far above its limit (the solver chatters,
  // every step still "ok"), then clean poses let it converge again.
  ControllerSettings settings;
  settings.estimator.type = estimation::EstimatorType::kDifferencing;
  settings.estimator.velocity_source = estimation::VelocitySource::kMocap;
  const ConvergenceSettings& c = settings.convergence;
  REQUIRE(c.enabled);
  Controller controller(settings, square());
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.02);
  // An independent model of the monitor, fed the residual each tick reports.
  bool expected_fault = false;
  double above_since = -1, below_since = -1;
  int faults = 0, noisy_faults = 0, cleared_after_noise = 0;
  for (int k = 0; k < 300; ++k) {
    const double t = k * 0.01;
    const bool noisy = k >= 50 && k < 150;
    State x(0.0, 0.0, 1.5, 0, 0, 0);
    if (noisy) x.head<2>() += Eigen::Vector2d(noise(rng), noise(rng));
    ControllerInput in = pose_input(x, t);
    in.has_velocity = false;
    const ControllerOutput out = tick(controller, in);
    if (out.nmpc_status != NmpcStatus::kOk) continue;
    if (out.residual > c.residual_limit) {
      below_since = -1;
      if (above_since < 0) above_since = t;
      if (t - above_since >= c.hold_s - 1e-9) expected_fault = true;
    } else {
      above_since = -1;
      if (out.residual <= c.clear_limit) {
        if (below_since < 0) below_since = t;
        if (t - below_since >= c.clear_s - 1e-9) expected_fault = false;
      } else {
        below_since = -1;
      }
    }
    INFO("tick " << k << " residual " << out.residual);
    CHECK((out.result == ControlResult::kSolverNotConverged) == expected_fault);
    if (out.result == ControlResult::kSolverNotConverged) {
      ++faults;
      noisy_faults += noisy;
      CHECK(out.u.isZero());
      CHECK(out.mode == ControlMode::kHover);
    } else {
      CHECK(out.result == ControlResult::kOk);
      cleared_after_noise += k >= 150;
    }
  }
  CHECK(noisy_faults > 50);        // most of the noisy second is reported
  CHECK(faults > noisy_faults);    // and it outlasts the noise (hysteresis) ...
  CHECK(cleared_after_noise > 0);  // ... but clears
}

TEST_CASE("start_mission sets mission time 0 and reset forgets the solution") {
  ControllerSettings settings;
  Controller controller(settings, square());
  const State x(0.0, 0.0, 1.5, 0, 0, 0);
  ControllerOutput out = tick(controller, pose_input(x, 10.0));
  CHECK(out.mission_t == 10.0);
  CHECK(out.reference.w == controller.mission().sample(10.0).w);
  controller.start_mission(10.0);
  out = tick(controller, pose_input(x, 10.01));
  CHECK(out.mission_t == Approx(0.01));
  CHECK(out.reference.w == controller.mission().sample(out.mission_t).w);

  // Hold 0.1 m ahead (one segment throughout, so only reset() restarts the integrator).
  ControllerInput in = pose_input(x, 10.02);
  in.hold = true;
  in.hold_target = Target(0.1, 0.0, 1.5, 0.0);
  for (int k = 2; k < 50; ++k) {
    in.t_s = in.pose.t_s = in.velocity.t_s = 10 + k * 0.01;
    out = tick(controller, in);
  }
  REQUIRE(controller.solver().initialized());
  REQUIRE(out.tpc.integral(0) > 0.04);  // ~0.1 m for ~0.48 s
  const double horizon_before = controller.solver().horizon();
  controller.reset();
  CHECK_FALSE(controller.solver().initialized());
  // The next tick, 10 s later: a cold start (T(0) = 0 again) with the TPC
  // integrator restarted and integrating over the first tick's nominal dt
  // (not the 10 s gap, nor its 0.1 s clamp); mission time is kept.
  in.t_s = in.pose.t_s = in.velocity.t_s = 20.0;
  out = tick(controller, in);
  CHECK(out.result == ControlResult::kOk);
  CHECK(controller.solver().horizon() < horizon_before);
  CHECK(controller.solver().horizon() == 0.0);
  CHECK(out.tpc.integral(0) == Approx(0.1 * 0.01));
  CHECK(out.mission_t == Approx(10.0));
}

TEST_CASE("dt is the nominal period first then the measured one within 0 and 10 periods") {
  // Observed through the TPC's continuous integral: it grows by e dt per tick.
  ControllerSettings settings;
  Controller controller(settings, square());
  ControllerInput in = pose_input(State(0.0, 0.0, 1.5, 0, 0, 0), 0.0);
  in.hold = true;
  in.hold_target = Target(0.1, 0.0, 1.5, 0.0);  // e_x = 0.1 m
  const auto at = [&](double t) {
    in.t_s = in.pose.t_s = in.velocity.t_s = t;
    return tick(controller, in).tpc.integral(0);
  };
  CHECK(at(0.0) == Approx(0.1 * 0.01));   // first tick: 1 / rate_hz
  CHECK(at(0.02) == Approx(0.1 * 0.03));  // measured 20 ms
  // A caller stalled for 5 s integrates one bounded step (10 periods), not 5 s.
  CHECK(at(5.02) == Approx(0.1 * 0.13));
  // A clock that steps back does not integrate backwards (dt 0; the pose is
  // not newer, so the estimate stays as it was).
  CHECK(at(5.0) == Approx(0.1 * 0.13));
}

TEST_CASE("convergence settings come from control.nmpc.convergence and are checked") {
  auto cfg = config::Config::from_file(std::string(QUADTRACK_SOURCE_DIR) + "/config/default.yaml");
  const ConvergenceSettings d;
  auto s = ControllerSettings::from_config(cfg, "control");
  CHECK(s.convergence.enabled == d.enabled);
  CHECK(s.convergence.residual_limit == d.residual_limit);
  CHECK(s.convergence.hold_s == d.hold_s);
  CHECK(s.convergence.clear_limit == d.clear_limit);
  CHECK(s.convergence.clear_s == d.clear_s);
  cfg.set("control.nmpc.convergence.residual_limit", "2");
  cfg.set("control.nmpc.convergence.hold_s", "0.3");
  s = ControllerSettings::from_config(cfg, "control");
  CHECK(s.convergence.residual_limit == 2.0);
  CHECK(s.convergence.hold_s == 0.3);
  cfg.set("control.nmpc.convergence.clear_limit", "3");  // above the limit: no hysteresis
  CHECK_THROWS_WITH(ControllerSettings::from_config(cfg, "control"),
                    Catch::Contains("control.nmpc.convergence.clear_limit"));
  cfg.set("control.nmpc.convergence.clear_limit", "1");
  cfg.set("control.rate_hz", "200");
  cfg.set("control.estimator.latency_compensation_s", "0.7");  // beyond the 126-tick ring (0.63 s)
  CHECK_THROWS_WITH(ControllerSettings::from_config(cfg, "control"),
                    Catch::Contains("control.estimator.latency_compensation_s"));
  cfg.set("control.estimator.latency_compensation_s", "0.6");
  CHECK_NOTHROW(ControllerSettings::from_config(cfg, "control"));
  cfg.set("control.estimator.latency_compensation_s", "1.5");  // beyond the key's range
  CHECK_THROWS_WITH(ControllerSettings::from_config(cfg, "control"),
                    Catch::Contains("control.estimator.latency_compensation_s"));
}
