#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <random>

#include "quadtrack/control/follow/target_filter.hpp"

using namespace quadtrack;
using namespace quadtrack::control;

namespace {
TargetObservation at(double t, double x, double y, double z, double psi) {
  return {t, Target(x, y, z, psi)};
}
}  // namespace

TEST_CASE("target filter - a constant-velocity target's velocity from noisy poses") {
  TargetFilter filter;  // 3 mm position noise, as the settings assume
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.003);
  const Target v(0.3, -0.2, 0.05, 0.1);
  CHECK(filter.observe(at(0, 0, 0, 0, 0)) == TargetFilterResult::kStarted);
  Target mean = Target::Zero();
  double worst = 0;
  int n = 0;
  for (int k = 1; k <= 1000; ++k) {
    const double t = 0.01 * k;
    const auto r = filter.observe(
        at(t, v(0) * t + noise(rng), v(1) * t + noise(rng), v(2) * t + noise(rng), v(3) * t));
    REQUIRE(r == TargetFilterResult::kCorrected);
    if (t > 3.0) {  // converged: unbiased, and each estimate within its noise
      mean += filter.velocity();
      worst = std::max(worst, (filter.velocity() - v).head<3>().norm());
      ++n;
    }
  }
  mean /= n;
  // The steady-state velocity std. dev. is 0.06 m/s per axis (accel_noise 0.3):
  // the mean over 7 s is within 1 cm/s, each estimate within 4 std. dev.
  INFO("mean velocity " << mean.transpose() << ", worst error " << worst);
  CHECK((mean - v).head<3>().norm() < 0.01);
  CHECK(worst < 0.25);
  CHECK(filter.velocity()(3) == Approx(0.1).margin(0.01));
  // Extrapolation at constant velocity.
  const Target now = filter.pose_at(10.0);
  const Target ahead = filter.pose_at(10.5);
  CHECK((ahead - now - 0.5 * filter.velocity()).norm() < 1e-12);
  CHECK(now(0) == Approx(3.0).margin(0.01));
}

TEST_CASE("target filter - a jump restarts it there with zero velocity") {
  TargetFilter filter;
  for (int k = 0; k <= 100; ++k) filter.observe(at(0.01 * k, 0.2 * 0.01 * k, 0, 1, 0));
  REQUIRE(filter.velocity()(0) == Approx(0.2).margin(0.01));
  // 2 m in one frame: not a motion.
  CHECK(filter.observe(at(1.02, 2.2, 0, 1, 0)) == TargetFilterResult::kRestartedJump);
  CHECK(filter.velocity().isZero());
  CHECK(filter.pose_at(1.02)(0) == 2.2);
  // Half a metre off the prediction is still a motion (the limit is reset_jump_m).
  TargetFilter other;
  other.observe(at(0, 0, 0, 0, 0));
  CHECK(other.observe(at(0.01, 0.45, 0, 0, 0)) == TargetFilterResult::kCorrected);
}

TEST_CASE("target filter - gaps restart it and stale or bad poses are ignored") {
  TargetFilter filter;
  filter.observe(at(0, 0, 0, 0, 0));
  filter.observe(at(0.01, 0.01, 0, 0, 0));
  CHECK(filter.observe(at(0.01, 0.02, 0, 0, 0)) == TargetFilterResult::kIgnored);   // same time
  CHECK(filter.observe(at(0.005, 0.02, 0, 0, 0)) == TargetFilterResult::kIgnored);  // older
  CHECK(filter.observe(at(0.02, std::nan(""), 0, 0, 0)) == TargetFilterResult::kIgnored);
  CHECK(filter.time() == 0.01);
  CHECK(filter.observe(at(0.6, 0.3, 0, 0, 0)) == TargetFilterResult::kRestartedGap);
  CHECK(filter.velocity().isZero());
  filter.reset();
  CHECK_FALSE(filter.initialized());
  CHECK(filter.observe(at(0.7, 0, 0, 0, 0)) == TargetFilterResult::kStarted);
}

TEST_CASE("target filter - yaw is unwrapped across pi") {
  TargetFilter filter;
  const double rate = 1.0;  // rad/s, through +pi and on
  double psi = 2.8;
  for (int k = 0; k <= 100; ++k) {
    const double wrapped = std::remainder(psi, 2 * std::numbers::pi);
    filter.observe(at(0.01 * k, 0, 0, 0, wrapped));
    psi += rate * 0.01;
  }
  CHECK(filter.pose_at(1.0)(3) == Approx(3.8).margin(0.01));  // not 3.8 - 2 pi
  CHECK(filter.velocity()(3) == Approx(rate).margin(0.02));
}
