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

EstimatorSettings mocap_only(EstimatorType type = EstimatorType::kDifferencing) {
  EstimatorSettings s;
  s.type = type;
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
  // Raw differencing r_k = (n_k - n_(k-1)) / dt has variance 2 s^2/dt^2 and
  // lag-1 covariance -s^2/dt^2; the filter y = (1 - a) sum a^j r_(k-j), with
  // a = exp(-dt/tau), then has variance 2 (1 - a)^2 / (1 + a) s^2/dt^2:
  // 0.029 m/s here. Margin 15% for the sampling error of ~1900 correlated samples.
  const double a = std::exp(-dt * 2 * std::numbers::pi * s.velocity_cutoff_hz);
  const double expected = std::sqrt(2 * (1 - a) * (1 - a) / (1 + a)) * 0.001 / dt;
  CHECK(expected == Approx(0.029).epsilon(0.01));
  CHECK(rms == Approx(expected).epsilon(0.15));
}

TEST_CASE("yaw is unwrapped across +-pi") {
  const EstimatorType type = GENERATE(EstimatorType::kKalman, EstimatorType::kDifferencing);
  INFO(to_string(type));
  StateEstimator est(mocap_only(type));
  const double dt = 0.01;
  double psi = 3.0;
  for (int k = 0; k < 50; ++k) {
    add_pose(est, {k * dt, 0, 0, 1, wrap_angle(psi)});
    psi += 0.02;
  }
  Estimate e;
  estimate(est, 0.5, e);
  // Continuous, above pi (a wrap would be 2 pi off). The filter's model has no
  // yaw rate for u_psi = 0, so it lags the 2 rad/s turn a little: 0.05 rad band.
  CHECK(e.x(kPsi) == Approx(psi - 0.02).margin(type == EstimatorType::kKalman ? 0.05 : 1e-9));
}

TEST_CASE("non-finite and out-of-order samples are rejected and counted") {
  const EstimatorType type = GENERATE(EstimatorType::kKalman, EstimatorType::kDifferencing);
  INFO(to_string(type));
  StateEstimator est(mocap_only(type));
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
  // Rejected samples left no trace: the same as an estimator given only the good ones.
  StateEstimator clean(mocap_only(type));
  add_pose(clean, {0.00, 0, 0, 1, 0});
  add_pose(clean, {0.01, 0.01, 0, 1, 0});
  Estimate c;
  estimate(clean, 0.01, c);
  CHECK(e.x == c.x);
  if (type == EstimatorType::kDifferencing) {
    CHECK(e.x(kX) == Approx(0.01));
    CHECK(e.x(kVx) == Approx(1.0));
  }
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
  CHECK(add_pose(est, {0.51, 0.5, 0, 1, 0}) == MeasurementResult::kAcceptedAfterGap);
  CHECK(est.counters().gaps == 1);
  CHECK(estimate(est, 0.51, e) == EstimateStatus::kVelocityStale);
  add_pose(est, {0.52, 0.502, 0, 1, 0});
  CHECK(estimate(est, 0.52, e) == EstimateStatus::kOk);
  CHECK(e.x(kVx) == Approx(0.2));
}

TEST_CASE("staleness is reported against the query time") {
  const EstimatorType type = GENERATE(EstimatorType::kKalman, EstimatorType::kDifferencing);
  INFO(to_string(type));
  EstimatorSettings s = mocap_only(type);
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
  s.type = EstimatorType::kDifferencing;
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
  s.type = GENERATE(EstimatorType::kKalman, EstimatorType::kDifferencing);
  INFO(to_string(s.type));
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

namespace {
// A flight of eq. (3) itself (1 ms Euler steps) under smooth commands, its poses
// with 2 mm of mocap noise at 100 Hz. Returns the RMS velocity error of `type`.
double velocity_error_rms(EstimatorType type) {
  EstimatorSettings s = mocap_only(type);
  StateEstimator est(s);
  const model::QuadrotorModel plant(s.model);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  State x = State::Zero();
  x(kZ) = 1.5;
  model::Control u = model::Control::Zero();  // sent after the previous update
  double sum_sq = 0;
  int n = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double t = k * 0.01;
    if (k > 0) {
      for (int i = 0; i < 10; ++i) x += plant.dynamics(x, u) * 0.001;
    }
    EstimatorInput in;
    in.t_s = t;
    in.has_pose = true;
    in.pose = {t, x(kX) + noise(rng), x(kY) + noise(rng), x(kZ) + noise(rng), x(kPsi)};
    in.u = u;
    Estimate e;
    const EstimateStatus status = est.update(in, e);
    if (t >= 2.0) {
      REQUIRE(status == EstimateStatus::kOk);
      sum_sq += (e.x.tail<2>() - x.tail<2>()).squaredNorm();
      ++n;
    }
    u << 0.3 * std::sin(t), 0.2 * std::cos(0.7 * t), 0.0, 0.3 * std::sin(0.3 * t);
  }
  return std::sqrt(sum_sq / n);
}
}  // namespace

TEST_CASE("the Kalman filter estimates velocity from noisy poses and the commands") {
  const double kalman = velocity_error_rms(EstimatorType::kKalman);
  const double differencing = velocity_error_rms(EstimatorType::kDifferencing);
  INFO("RMS velocity error: kalman " << kalman << " m/s, differencing " << differencing);
  // Measured 0.0024 and 0.15 m/s: a bound at 2x the Kalman figure, and the
  // filter at least 10x better than differencing on the same poses.
  CHECK(kalman < 0.005);
  CHECK(kalman * 10 < differencing);
}

TEST_CASE("latency compensation predicts over the delay with the commands sent") {
  EstimatorSettings s = mocap_only(EstimatorType::kDifferencing);
  s.latency_compensation_s = 0.1;
  StateEstimator est(s);
  model::Control u = model::Control::Zero();
  u(model::kUf) = 0.5;
  Estimate e;
  for (int k = 0; k <= 30; ++k) {  // standing still, u_f = 0.5 sent every tick
    EstimatorInput in;
    in.t_s = k * 0.01;
    in.has_pose = true;
    in.pose = {in.t_s, 0, 0, 1, 0};
    in.u = u;
    est.update(in, e);
  }
  // Measured v = 0; over the next 0.1 s the commands already sent act:
  // v(L) = g u (1 - exp(d L)) / (-d) with damping d < 0.
  const double d = s.model.velocity_damping;
  const double g = s.model.velocity_gain;
  const double expected = g * 0.5 * (1 - std::exp(d * 0.1)) / -d;
  CHECK(expected == Approx(0.0711).epsilon(0.01));
  CHECK(e.x(kVx) == Approx(expected).epsilon(0.01));  // 1%: the 5 ms Euler steps
  CHECK(e.x(kX) > 0.0);                               // moved forward meanwhile
  s.latency_compensation_s = 0;
  StateEstimator uncompensated(s);
  EstimatorInput in;
  in.has_pose = true;
  in.pose = {0, 0, 0, 1, 0};
  uncompensated.update(in, e);
  in.t_s = in.pose.t_s = 0.01;
  in.u = u;
  uncompensated.update(in, e);
  CHECK(e.x(kVx) == 0.0);
}

TEST_CASE("the Kalman filter fuses navdata velocity and restarts after a gap") {
  EstimatorSettings s;
  s.type = EstimatorType::kKalman;
  s.max_dt_s = 0.1;
  StateEstimator est(s);
  Estimate e;
  EstimatorInput in;
  in.has_pose = in.has_velocity = true;
  // The steady command of 0.4 m/s (eq. 3: 0 = d v + g u), as if it had been sent all along.
  in.u(model::kUf) = -s.model.velocity_damping * 0.4 / s.model.velocity_gain;
  for (int k = 0; k <= 20; ++k) {  // navdata says 0.4 m/s, poses agree (moving at 0.4)
    in.t_s = in.pose.t_s = in.velocity.t_s = k * 0.01;
    in.pose.x = 0.4 * in.t_s;
    in.pose.z = 1.0;
    in.velocity.vx_V = 0.4;
    REQUIRE(est.update(in, e) == EstimateStatus::kOk);
  }
  CHECK(e.velocity_from_navdata);
  CHECK(e.x(kVx) == Approx(0.4).margin(0.005));
  // A 0.5 s gap, poses only: restarted, velocity unknown until a second pose.
  in.has_velocity = false;
  in.t_s = in.pose.t_s = 0.7;
  in.pose.x = 1.0;  // within the jump gate's reach after a gap (1.35 m)
  CHECK(est.update(in, e) == EstimateStatus::kVelocityStale);
  CHECK(e.pose_result == MeasurementResult::kAcceptedAfterGap);
  CHECK(e.x(kX) == 1.0);
  in.t_s = in.pose.t_s = 0.71;
  CHECK(est.update(in, e) == EstimateStatus::kOk);
}

TEST_CASE("the Kalman estimate long after the last pose is bounded - stale and held") {
  // Without mocap for an hour the daemon still asks for an estimate on every
  // deadline tick: the prediction stops pose_timeout_s after the filter's
  // last measurement (it is stale from there on), so each call costs the same.
  EstimatorSettings s = mocap_only(EstimatorType::kKalman);
  s.velocity_source = VelocitySource::kAuto;
  StateEstimator est(s);
  model::Control u = model::Control::Zero();
  u(model::kUf) = 0.5;
  Estimate e;
  for (int k = 0; k <= 100; ++k) {  // 1 s of poses moving forward, u_f = 0.5 sent
    EstimatorInput in;
    in.t_s = k * 0.01;
    in.has_pose = true;
    in.pose = {in.t_s, 0.002 * k * k * 0.01, 0, 1, 0};
    in.u = u;
    est.update(in, e);
  }
  Estimate soon, hour;
  CHECK(estimate(est, 1.0 + s.pose_timeout_s + 0.5, soon) == EstimateStatus::kPoseStale);
  CHECK(estimate(est, 3601.0, hour) == EstimateStatus::kPoseStale);
  CHECK(hour.pose_age_s == Approx(3600.0));
  CHECK(hour.x.allFinite());
  CHECK(hour.x.isApprox(soon.x));
  // A navdata velocity an hour later is not fused (the filter is stale; the
  // next pose restarts it), so the held estimate does not move either.
  EstimatorInput late;
  late.t_s = 3601.0;
  late.has_velocity = true;
  late.velocity = {3601.0, 1.0, 1.0};
  est.update(late, e);
  CHECK(e.status == EstimateStatus::kPoseStale);
  CHECK(e.x.isApprox(soon.x));
}

// --- the mocap jump gate (jump_gate.hpp): a pose out of the vehicle's reach is
// refused, counted and leaves no trace; a real re-location is taken after
// relocate_s of consistent poses. The default gate: 0.1 m + 5 m/s, 0.3 rad +
// 6 rad/s, up to 0.25 s; re-locate after 2 s.

namespace {
// The track: 1 m/s along x at 1 m height, 100 Hz.
PoseMeasurement track(int k) {
  const double t = k * 0.01;
  return {t, 0.5 + t, -0.2, 1.0, 0.1};
}
}  // namespace

TEST_CASE("a pose out of reach is refused counted and leaves no trace") {
  const EstimatorType type = GENERATE(EstimatorType::kKalman, EstimatorType::kDifferencing);
  INFO(to_string(type));
  StateEstimator est(mocap_only(type));
  StateEstimator clean(mocap_only(type));
  // What a corrupted byte in a VRPN report makes of a pose: a position far
  // off, a huge one, or a yaw turned round.
  const auto corrupt = [](PoseMeasurement p, int which) {
    if (which == 0) p.x += 5.0;
    if (which == 1) p.z = 3.2e17;
    if (which == 2) p.psi += 2.0;
    return p;
  };
  int refused = 0;
  for (int k = 0; k < 100; ++k) {
    const PoseMeasurement p = track(k);
    if (k > 10 && k % 10 == 0) {
      // The corrupted datagram replaces a good one (the same time).
      CHECK(add_pose(est, corrupt(p, refused % 3)) == MeasurementResult::kJump);
      ++refused;
      continue;
    }
    REQUIRE(accepted(add_pose(est, p)));
    add_pose(clean, p);
  }
  CHECK(est.counters().rejected_jump == static_cast<std::uint64_t>(refused));
  CHECK(est.counters().relocations == 0);
  Estimate e, c;
  REQUIRE(estimate(est, 0.99, e) == EstimateStatus::kOk);
  estimate(clean, 0.99, c);
  // The same as an estimator that never saw them (the commands are all zero).
  CHECK((e.x - c.x).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("refused poses do not make the estimate fresh") {
  const EstimatorType type = GENERATE(EstimatorType::kKalman, EstimatorType::kDifferencing);
  INFO(to_string(type));
  StateEstimator est(mocap_only(type));
  for (int k = 0; k < 50; ++k) REQUIRE(accepted(add_pose(est, track(k))));
  // Then only garbage, for longer than pose_timeout_s (0.25 s).
  Estimate e;
  for (int k = 50; k < 90; ++k) {
    PoseMeasurement p = track(k);
    p.y += (k % 2 == 0 ? 4.0 : -4.0);  // out of reach even after the horizon, and not consistent
    EstimatorInput in;
    in.t_s = p.t_s;
    in.has_pose = true;
    in.pose = p;
    est.update(in, e);
    CHECK(e.pose_result == MeasurementResult::kJump);
  }
  CHECK(e.status == EstimateStatus::kPoseStale);
  CHECK(e.pose_age_s == Approx(0.89 - 0.49));
  // Garbage that does not agree with itself never re-locates, however long it lasts.
  for (int k = 90; k < 600; ++k) {
    PoseMeasurement p = track(k);
    p.y += (k % 2 == 0 ? 4.0 : -4.0);
    CHECK(add_pose(est, p) == MeasurementResult::kJump);
  }
  CHECK(est.counters().relocations == 0);
  CHECK(est.counters().rejected_jump == 550);
}

TEST_CASE("the bound grows with the time since the last accepted pose") {
  StateEstimator est(mocap_only(EstimatorType::kKalman));
  REQUIRE(add_pose(est, {0.0, 0, 0, 1, 0}) == MeasurementResult::kAccepted);
  // One tick later 0.1 m + 5 m/s x 0.01 s = 0.15 m is within reach, 0.2 m is not.
  CHECK(add_pose(est, {0.01, 0.2, 0, 1, 0}) == MeasurementResult::kJump);
  CHECK(add_pose(est, {0.01, 0.14, 0, 1, 0}) == MeasurementResult::kAccepted);
  // Yaw: 0.3 rad + 6 rad/s x 0.01 s.
  CHECK(add_pose(est, {0.02, 0.14, 0, 1, 0.4}) == MeasurementResult::kJump);
  CHECK(add_pose(est, {0.02, 0.14, 0, 1, 0.35}) == MeasurementResult::kAccepted);
  // Across +-pi the turn is the short way round.
  StateEstimator wrap(mocap_only(EstimatorType::kKalman));
  REQUIRE(add_pose(wrap, {0.0, 0, 0, 1, 3.1}) == MeasurementResult::kAccepted);
  CHECK(accepted(add_pose(wrap, {0.01, 0, 0, 1, -3.1})));
  // After a 0.1 s gap 0.1 + 5 x 0.1 = 0.6 m; after a 1 s blackout no more than
  // the horizon's 0.1 + 5 x 0.25 = 1.35 m (a gap restart).
  CHECK(add_pose(est, {0.12, 0.8, 0, 1, 0.35}) == MeasurementResult::kJump);
  CHECK(add_pose(est, {0.12, 0.7, 0, 1, 0.35}) == MeasurementResult::kAccepted);
  CHECK(add_pose(est, {1.12, 2.2, 0, 1, 0.35}) == MeasurementResult::kJump);
  CHECK(add_pose(est, {1.12, 1.9, 0, 1, 0.35}) == MeasurementResult::kAcceptedAfterGap);
}

TEST_CASE("scattered corrupted poses never re-locate the estimate") {
  StateEstimator est(mocap_only(EstimatorType::kKalman));
  StateEstimator clean(mocap_only(EstimatorType::kKalman));
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> far(-20.0, 20.0);
  std::bernoulli_distribution corrupted(0.3);
  int refused = 0;
  for (int k = 0; k < 1000; ++k) {  // 10 s, much longer than relocate_s
    PoseMeasurement p = track(k);
    if (k > 0 && corrupted(rng)) {
      p.x += (far(rng) > 0 ? 1.0 : -1.0) * (3.0 + std::abs(far(rng)));
      p.y += far(rng);
      CHECK(add_pose(est, p) == MeasurementResult::kJump);
      ++refused;
    } else {
      REQUIRE(accepted(add_pose(est, p)));
      add_pose(clean, p);
    }
  }
  CHECK(est.counters().rejected_jump == static_cast<std::uint64_t>(refused));
  CHECK(est.counters().relocations == 0);
  Estimate e, c;
  REQUIRE(estimate(est, 9.99, e) == EstimateStatus::kOk);
  estimate(clean, 9.99, c);
  CHECK((e.x - c.x).cwiseAbs().maxCoeff() < 1e-9);
}

TEST_CASE("a real re-location is taken after relocate_s of consistent poses") {
  const EstimatorType type = GENERATE(EstimatorType::kKalman, EstimatorType::kDifferencing);
  INFO(to_string(type));
  EstimatorSettings s = mocap_only(type);
  s.jump_gate.relocate_s = 0.5;
  StateEstimator est(s);
  for (int k = 0; k < 100; ++k) REQUIRE(accepted(add_pose(est, track(k))));
  // The body re-identified 3 m to the side (and turned): held still there.
  int refused = 0;
  MeasurementResult result = MeasurementResult::kNone;
  int k = 100;
  for (; k < 300; ++k) {
    const double t = k * 0.01;
    result = add_pose(est, {t, 1.5, 2.8, 0.9, 2.0});
    if (result != MeasurementResult::kJump) break;
    ++refused;
  }
  REQUIRE(result == MeasurementResult::kRelocated);
  // Refused for relocate_s (the first one starts the candidate, 50 ticks later it is taken).
  CHECK(refused >= 50);
  CHECK(refused <= 51);
  CHECK(est.counters().relocations == 1);
  for (++k; k < 320; ++k)
    REQUIRE(add_pose(est, {k * 0.01, 1.5, 2.8, 0.9, 2.0}) == MeasurementResult::kAccepted);
  Estimate e;
  REQUIRE(estimate(est, 3.19, e) == EstimateStatus::kOk);
  CHECK(e.x(kX) == Approx(1.5).margin(1e-3));
  CHECK(e.x(kY) == Approx(2.8).margin(1e-3));
  CHECK(e.x(kPsi) == Approx(2.0).margin(1e-3));
}

TEST_CASE("the jump gate's settings come from config and bad values name the key") {
  auto cfg = config::Config::from_string(
      "control: {estimator: {jump_gate: {position_m: 0.2, speed_mps: 4, relocate_s: 3}}}");
  const auto s = EstimatorSettings::from_config(cfg, "control.estimator");
  CHECK(s.jump_gate.enabled);
  CHECK(s.jump_gate.position_m == 0.2);
  CHECK(s.jump_gate.speed_mps == 4.0);
  CHECK(s.jump_gate.relocate_s == 3.0);
  for (const char* key : {"position_m", "speed_mps", "yaw_rad", "yaw_rate_rad_s", "relocate_s"}) {
    auto bad = config::Config::from_string("{}");
    const std::string name = std::string("control.estimator.jump_gate.") + key;
    bad.set(name, "0");
    CHECK_THROWS_WITH(EstimatorSettings::from_config(bad, "control.estimator"),
                      Catch::Contains(name));
  }
}

TEST_CASE("a disabled jump gate takes every pose") {
  EstimatorSettings s = mocap_only(EstimatorType::kKalman);
  s.jump_gate.enabled = false;
  StateEstimator est(s);
  REQUIRE(add_pose(est, {0.0, 0, 0, 1, 0}) == MeasurementResult::kAccepted);
  CHECK(add_pose(est, {0.01, 5, 0, 1, 0}) == MeasurementResult::kAccepted);
  CHECK(est.counters().rejected_jump == 0);
}
