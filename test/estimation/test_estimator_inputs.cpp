// What the state estimator takes in and how its Kalman filter recovers: every
// field of a measurement is checked for non-finite values; the velocity source
// selection, the command history and overflow handling. Seeded faults of
// tools/mutants.txt (estimator-*, kalman-*) are killed here.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "quadtrack/estimation/state_estimator.hpp"

using namespace quadtrack::estimation;
using quadtrack::model::Control;
using quadtrack::model::kVx;
using quadtrack::model::kX;

namespace {

// One update; `pose_x` NaN means no pose this tick.
Estimate tick(StateEstimator& est, double t, double pose_x, const Control& u = Control::Zero(),
              bool velocity = false, double vx = 0.0) {
  EstimatorInput in;
  in.t_s = t;
  in.u = u;
  in.has_pose = std::isfinite(pose_x);
  in.pose = {t, pose_x, 0.0, 1.0, 0.0};
  in.has_velocity = velocity;
  in.velocity = {t, vx, 0.0};
  Estimate e;
  est.update(in, e);
  return e;
}

EstimatorSettings kalman(VelocitySource source) {
  EstimatorSettings s;
  s.type = EstimatorType::kKalman;
  s.velocity_source = source;
  return s;
}

// Finite, but eq. (3) overflows on it within one step (gain 1.458 * 1.5e308).
const Control kOverflowing(1.5e308, 0.0, 0.0, 0.0);
const double kNoPose = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST_CASE("a non-finite value in any field of a pose or a velocity is rejected") {
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    for (int field = 0; field < 5; ++field) {
      StateEstimator est;
      double values[5] = {0.01, 0.1, 0.2, 1.0, 0.3};  // t, x, y, z, psi
      values[field] = bad;
      EstimatorInput in;
      in.t_s = 0.01;
      in.has_pose = true;
      in.pose = {values[0], values[1], values[2], values[3], values[4]};
      Estimate e;
      est.update(in, e);
      INFO("pose field " << field << " = " << bad);
      CHECK(e.pose_result == MeasurementResult::kNonFinite);
      CHECK(e.status == EstimateStatus::kNoPose);
      CHECK(est.counters().rejected_non_finite == 1);
    }
    for (int field = 0; field < 3; ++field) {
      StateEstimator est;
      double values[3] = {0.01, 0.5, -0.5};  // t, vx_V, vy_V
      values[field] = bad;
      EstimatorInput in;
      in.t_s = 0.01;
      in.has_velocity = true;
      in.velocity = {values[0], values[1], values[2]};
      Estimate e;
      est.update(in, e);
      INFO("velocity field " << field << " = " << bad);
      CHECK(e.velocity_result == MeasurementResult::kNonFinite);
      CHECK(est.counters().rejected_non_finite == 1);
      CHECK(est.counters().velocities == 0);
    }
  }
}

TEST_CASE("with the mocap velocity source the Kalman filter does not fuse navdata velocity") {
  StateEstimator est(kalman(VelocitySource::kMocap));
  Estimate e;
  for (int k = 0; k <= 100; ++k) e = tick(est, k * 0.01, 0.0, Control::Zero(), true, 2.0);
  REQUIRE(e.status == EstimateStatus::kOk);
  CHECK_FALSE(e.velocity_from_navdata);
  CHECK(std::abs(e.x(kVx)) < 0.05);  // standing still in the poses; navdata says 2 m/s
  // With the auto source navdata is fused and pulls vx up (the check above can fail).
  StateEstimator fused(kalman(VelocitySource::kAuto));
  for (int k = 0; k <= 100; ++k) e = tick(fused, k * 0.01, 0.0, Control::Zero(), true, 2.0);
  CHECK(e.velocity_from_navdata);
  CHECK(e.x(kVx) > 0.2);  // 0.35 m/s measured: the poses pull the other way
}

TEST_CASE("non-finite commands are not recorded as the filter's input") {
  StateEstimator est(kalman(VelocitySource::kMocap));
  const Control nan = Control::Constant(std::numeric_limits<double>::quiet_NaN());
  Estimate e;
  for (int k = 0; k <= 20; ++k) {
    e = tick(est, k * 0.01, 0.001 * k, nan);
    if (k >= 1) {
      INFO("tick " << k);
      CHECK(e.status == EstimateStatus::kOk);
      CHECK(e.x.allFinite());
    }
  }
}

TEST_CASE("a Kalman state that overflows is reported not finite and never ok") {
  StateEstimator est(kalman(VelocitySource::kMocap));
  tick(est, 0.00, 0.0);
  REQUIRE(tick(est, 0.01, 0.0).status == EstimateStatus::kOk);
  // No pose this tick; the command sent after the last one overflows the prediction.
  const Estimate e = tick(est, 0.02, kNoPose, kOverflowing);
  CHECK(e.status == EstimateStatus::kNotFinite);
}

TEST_CASE("a Kalman filter overflowed by a correction starts again from that pose") {
  StateEstimator est(kalman(VelocitySource::kMocap));
  tick(est, 0.00, 0.0);
  REQUIRE(tick(est, 0.01, 0.0).status == EstimateStatus::kOk);
  // (Within the jump gate's reach: 0.1 m + 5 m/s x 10 ms.)
  Estimate e = tick(est, 0.02, 0.12, kOverflowing);
  CHECK(e.x.allFinite());
  CHECK(e.x(kX) == Approx(0.12));
  CHECK(e.status == EstimateStatus::kVelocityStale);  // one pose since the restart
  e = tick(est, 0.03, 0.12);
  CHECK(e.status == EstimateStatus::kOk);
  CHECK(e.x.allFinite());
}
