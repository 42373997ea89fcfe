#include <catch2/catch.hpp>

#include "quadtrack/control/follow/reference_limiter.hpp"

using namespace quadtrack::control;
using Eigen::Vector3d;

TEST_CASE("limiter - a 2 m step is covered within the speed and acceleration limits") {
  LimiterSettings s;
  s.max_speed_mps = 0.5;
  s.max_accel_mps2 = 0.5;
  ReferenceLimiter limiter(s);
  limiter.reset(Vector3d::Zero(), Vector3d::Zero());
  const Vector3d goal(2, 0, 0);
  const double dt = 0.01;
  Vector3d v_prev = Vector3d::Zero();
  double max_x = 0, max_speed = 0, max_accel = 0;
  bool speed_limited = false;
  for (int k = 0; k < 1500; ++k) {
    const LimiterStep step = limiter.step(goal, Vector3d::Zero(), dt);
    speed_limited = speed_limited || step.speed_limited;
    max_speed = std::max(max_speed, limiter.velocity().norm());
    max_accel = std::max(max_accel, (limiter.velocity() - v_prev).norm() / dt);
    max_x = std::max(max_x, limiter.position()(0));
    v_prev = limiter.velocity();
  }
  CHECK(speed_limited);
  CHECK(max_speed <= 0.5 + 1e-12);
  CHECK(max_accel <= 0.5 + 1e-9);
  CHECK(limiter.position()(0) == Approx(2.0).margin(1e-3));
  CHECK(limiter.velocity().norm() < 1e-3);
  // Braking at the bound: it arrives without overshoot beyond a centimetre.
  CHECK(max_x < 2.01);
}

TEST_CASE("limiter - a desired point moving within the limits is followed exactly") {
  ReferenceLimiter limiter;
  limiter.reset(Vector3d::Zero(), Vector3d::Zero());
  const Vector3d v(0.2, 0.1, 0);
  const double dt = 0.01;
  for (int k = 1; k <= 2000; ++k) limiter.step(v * (k * dt), v, dt);
  CHECK((limiter.position() - v * 20.0).norm() < 1e-6);
  CHECK((limiter.velocity() - v).norm() < 1e-9);
}

TEST_CASE("limiter - a start faster than max_speed is clamped - and dt 0 does nothing") {
  LimiterSettings s;
  s.max_speed_mps = 0.3;
  ReferenceLimiter limiter(s);
  limiter.reset(Vector3d(1, 2, 3), Vector3d(1, 0, 0));
  CHECK(limiter.velocity().norm() == Approx(0.3));
  const auto step = limiter.step(Vector3d::Zero(), Vector3d::Zero(), 0.0);
  CHECK_FALSE(step.speed_limited);
  CHECK(limiter.position() == Vector3d(1, 2, 3));
}
