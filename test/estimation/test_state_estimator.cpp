#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "quadtrack/config/config.hpp"
#include "quadtrack/estimation/angle.hpp"
#include "quadtrack/estimation/state_estimator.hpp"

using namespace quadtrack;
using namespace quadtrack::estimation;
using model::kPsi;
using model::kVx;
using model::kVy;
using model::kX;
using model::kY;
using model::kZ;

namespace {
// One update per measurement, through the estimator's only per-tick call.
MeasurementResult add_pose(StateEstimator& est, const PoseMeasurement& pose) {
  EstimatorInput in;
  in.t_s = pose.t_s;
  in.has_pose = true;
  in.pose = pose;
  Estimate e;
  est.update(in, e);
  return e.pose_result;
}

MeasurementResult add_velocity(StateEstimator& est, const VelocityMeasurement& velocity) {
  EstimatorInput in;
  in.t_s = velocity.t_s;
  in.has_velocity = true;
  in.velocity = velocity;
  Estimate e;
  est.update(in, e);
  return e.velocity_result;
}

EstimateStatus estimate(StateEstimator& est, double t_s, Estimate& e) {
  EstimatorInput in;
  in.t_s = t_s;
  return est.update(in, e);
}

EstimatorSettings mocap_only() {
  EstimatorSettings s;
  s.velocity_source = VelocitySource::kMocap;
  return s;
}
}  // namespace

TEST_CASE("wrap_angle maps angles into -pi exclusive to pi inclusive") {
  CHECK(wrap_angle(0.0) == 0.0);
  CHECK(wrap_angle(3 * std::numbers::pi) == Approx(std::numbers::pi));
  CHECK(wrap_angle(-std::numbers::pi) == Approx(std::numbers::pi));
  CHECK(wrap_angle(2 * std::numbers::pi + 0.1) == Approx(0.1));
  CHECK(wrap_angle(-0.1 - 4 * std::numbers::pi) == Approx(-0.1));
}

TEST_CASE("differencing recovers a constant world velocity in the vehicle frame") {
  StateEstimator est(mocap_only());
  const double psi = 0.6, vx_W = 0.3, vy_W = -0.2, dt = 0.01;
  Estimate e;
  CHECK(estimate(est, 0.0, e) == EstimateStatus::kNoPose);
  for (int k = 0; k <= 100; ++k) {
    const double t = k * dt;
    REQUIRE(add_pose(est, {t, 1.0 + vx_W * t, 2.0 + vy_W * t, 1.5, psi}) ==
            MeasurementResult::kAccepted);
  }
  REQUIRE(estimate(est, 1.0, e) == EstimateStatus::kOk);
  CHECK(e.x(kX) == Approx(1.3));
  CHECK(e.x(kY) == Approx(1.8));
  CHECK(e.x(kZ) == Approx(1.5));
  CHECK(e.x(kPsi) == Approx(psi));
  // v_V = R(-psi) v_W.
  CHECK(e.x(kVx) == Approx(std::cos(psi) * vx_W + std::sin(psi) * vy_W).margin(1e-9));
  CHECK(e.x(kVy) == Approx(-std::sin(psi) * vx_W + std::cos(psi) * vy_W).margin(1e-9));
  CHECK_FALSE(e.velocity_from_navdata);
}

TEST_CASE("the velocity filter attenuates mocap noise") {
  EstimatorSettings s = mocap_only();
  s.velocity_cutoff_hz = 5.0;
  StateEstimator est(s);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.001);  // 1 mm
  const double dt = 0.01;
  double sum_sq = 0;
  int n = 0;
  for (int k = 0; k < 2000; ++k) {
    add_pose(est, {k * dt, noise(rng), noise(rng), 1.0, 0.0});
    Estimate e;
    if (k > 100 && estimate(est, k * dt, e) == EstimateStatus::kOk) {
      sum_sq += e.x(kVx) * e.x(kVx);
      ++n;
    }
  }
  const double rms = std::sqrt(sum_sq / n);
  // Raw differencing: sqrt(2) * 1 mm / 10 ms = 0.141 m/s. A 5 Hz first-order
  // filter on white noise at 100 Hz passes about a quarter of it.
  CHECK(rms < 0.06);
  CHECK(rms > 0.01);  // it is still a filter, not a zero
}

TEST_CASE("yaw is unwrapped across +-pi") {
  StateEstimator est(mocap_only());
  const double dt = 0.01;
  double psi = 3.0;
  for (int k = 0; k < 50; ++k) {
    add_pose(est, {k * dt, 0, 0, 1, wrap_angle(psi)});
    psi += 0.02;
  }
  Estimate e;
  estimate(est, 0.5, e);
  CHECK(e.x(kPsi) == Approx(psi - 0.02));  // continuous, above pi
}

TEST_CASE("non-finite and out-of-order samples are rejected and counted") {
  StateEstimator est(mocap_only());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CHECK(add_pose(est, {0.0, nan, 0, 0, 0}) == MeasurementResult::kNonFinite);
  CHECK(add_pose(est, {0.0, 0, 0, 0, inf}) == MeasurementResult::kNonFinite);
  CHECK(add_pose(est, {nan, 0, 0, 0, 0}) == MeasurementResult::kNonFinite);
  CHECK(add_pose(est, {0.00, 0, 0, 1, 0}) == MeasurementResult::kAccepted);
  CHECK(add_pose(est, {0.01, 0.01, 0, 1, 0}) == MeasurementResult::kAccepted);
  CHECK(add_pose(est, {0.01, 5, 5, 5, 0}) == MeasurementResult::kNotNewer);
  CHECK(add_pose(est, {0.005, 5, 5, 5, 0}) == MeasurementResult::kNotNewer);
  CHECK(add_velocity(est, {0.0, nan, 0}) == MeasurementResult::kNonFinite);
  CHECK(est.counters().rejected_non_finite == 4);
  CHECK(est.counters().rejected_not_newer == 2);
  CHECK(est.counters().poses == 2);
  Estimate e;
  REQUIRE(estimate(est, 0.01, e) == EstimateStatus::kOk);
  CHECK(e.x(kX) == Approx(0.01));  // rejected samples left no trace
  CHECK(e.x(kVx) == Approx(1.0));
}

TEST_CASE("close samples are not differenced and long gaps restart differencing") {
  EstimatorSettings s = mocap_only();
  s.min_dt_s = 0.005;
  s.max_dt_s = 0.1;
  StateEstimator est(s);
  add_pose(est, {0.00, 0.0, 0, 1, 0});
  add_pose(est, {0.01, 0.01, 0, 1, 0});
  Estimate e;
  estimate(est, 0.01, e);
  CHECK(e.x(kVx) == Approx(1.0));
  // 1 ms later, a 1 cm jump: differencing over 1 ms would say 10 m/s.
  CHECK(add_pose(est, {0.011, 0.02, 0, 1, 0}) == MeasurementResult::kAccepted);
  estimate(est, 0.011, e);
  CHECK(e.x(kX) == Approx(0.02));  // position taken
  CHECK(e.x(kVx) == Approx(1.0));  // velocity untouched
  // A 0.5 s gap: accepted, but no velocity until the next difference.
  CHECK(add_pose(est, {0.51, 3.0, 0, 1, 0}) == MeasurementResult::kAcceptedAfterGap);
  CHECK(est.counters().gaps == 1);
  CHECK(estimate(est, 0.51, e) == EstimateStatus::kVelocityStale);
  add_pose(est, {0.52, 3.002, 0, 1, 0});
  CHECK(estimate(est, 0.52, e) == EstimateStatus::kOk);
  CHECK(e.x(kVx) == Approx(0.2));
}

TEST_CASE("staleness is reported against the query time") {
  EstimatorSettings s = mocap_only();
  s.pose_timeout_s = 0.1;
  StateEstimator est(s);
  add_pose(est, {1.00, 0, 0, 1, 0});
  add_pose(est, {1.01, 0, 0, 1, 0});
  Estimate e;
  CHECK(estimate(est, 1.05, e) == EstimateStatus::kOk);
  CHECK(e.pose_age_s == Approx(0.04));
  CHECK(estimate(est, 1.2, e) == EstimateStatus::kPoseStale);
  CHECK(e.pose_age_s == Approx(0.19));
}

TEST_CASE("auto source prefers fresh navdata and falls back to mocap") {
  EstimatorSettings s;
  s.velocity_source = VelocitySource::kAuto;
  s.velocity_timeout_s = 0.1;
  StateEstimator est(s);
  for (int k = 0; k <= 10; ++k) add_pose(est, {k * 0.01, 0.5 * k * 0.01, 0, 1, 0});
  add_velocity(est, {0.1, 0.7, -0.1});
  Estimate e;
  REQUIRE(estimate(est, 0.1, e) == EstimateStatus::kOk);
  CHECK(e.velocity_from_navdata);
  CHECK(e.x(kVx) == 0.7);
  CHECK(e.x(kVy) == -0.1);
  // Navdata goes quiet; mocap keeps coming.
  for (int k = 11; k <= 40; ++k) add_pose(est, {k * 0.01, 0.5 * k * 0.01, 0, 1, 0});
  REQUIRE(estimate(est, 0.4, e) == EstimateStatus::kOk);
  CHECK_FALSE(e.velocity_from_navdata);
  CHECK(e.x(kVx) == Approx(0.5));
}

TEST_CASE("navdata-only source reports stale velocity") {
  EstimatorSettings s;
  s.velocity_source = VelocitySource::kNavdata;
  s.velocity_timeout_s = 0.1;
  StateEstimator est(s);
  add_pose(est, {0.0, 0, 0, 1, 0});
  Estimate e;
  CHECK(estimate(est, 0.0, e) == EstimateStatus::kVelocityStale);
  add_velocity(est, {0.0, 0.1, 0.2});
  CHECK(estimate(est, 0.05, e) == EstimateStatus::kOk);
  add_pose(est, {0.2, 0, 0, 1, 0});
  CHECK(estimate(est, 0.2, e) == EstimateStatus::kVelocityStale);
}

TEST_CASE("settings come from config and bad values name the key") {
  auto cfg = config::Config::from_string(
      "control: {estimator: {velocity_source: mocap, velocity_cutoff_hz: 4}}");
  const auto s = EstimatorSettings::from_config(cfg, "control.estimator");
  CHECK(s.velocity_source == VelocitySource::kMocap);
  CHECK(s.velocity_cutoff_hz == 4.0);
  cfg.set("control.estimator.velocity_source", "gps");
  CHECK_THROWS_WITH(EstimatorSettings::from_config(cfg, "control.estimator"),
                    Catch::Contains("control.estimator.velocity_source"));
  cfg.set("control.estimator.velocity_source", "auto");
  cfg.set("control.estimator.min_dt_s", "0.5");
  cfg.set("control.estimator.max_dt_s", "0.2");
  CHECK_THROWS_WITH(EstimatorSettings::from_config(cfg, "control.estimator"),
                    Catch::Contains("control.estimator.max_dt_s"));
}
