#include <catch2/catch.hpp>
#include <random>

#include "quadtrack/config/config.hpp"
#include "quadtrack/model/quadrotor_model.hpp"
#include "quadtrack/plant/plant.hpp"

using namespace quadtrack;
using model::Control;
using model::State;

TEST_CASE("analytic Jacobians match central finite differences at random points") {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> dist(-3.0, 3.0);
  const model::QuadrotorModel m;
  for (int trial = 0; trial < 50; ++trial) {
    State x;
    Control u;
    for (int i = 0; i < 6; ++i) x(i) = dist(rng);
    for (int i = 0; i < 4; ++i) u(i) = dist(rng) / 3.0;
    const model::StateJacobian a = m.state_jacobian(x);
    const model::ControlJacobian b = m.control_jacobian();
    const double h = 1e-6;
    for (int j = 0; j < 6; ++j) {
      State dx = State::Zero();
      dx(j) = h;
      const State column = (m.dynamics(x + dx, u) - m.dynamics(x - dx, u)) / (2 * h);
      for (int i = 0; i < 6; ++i) REQUIRE(a(i, j) == Approx(column(i)).margin(1e-7));
    }
    for (int j = 0; j < 4; ++j) {
      Control du = Control::Zero();
      du(j) = h;
      const State column = (m.dynamics(x, u + du) - m.dynamics(x, u - du)) / (2 * h);
      for (int i = 0; i < 6; ++i) REQUIRE(b(i, j) == Approx(column(i)).margin(1e-7));
    }
  }
}

TEST_CASE("the paper's coefficients are the defaults and config overrides them") {
  const model::ModelParameters d;
  CHECK(d.velocity_damping == -0.5092);
  CHECK(d.velocity_gain == 1.458);
  CHECK(d.yaw_rate_gain == 1.6);
  CHECK(d.climb_gain == 1.0);
  auto cfg = config::Config::from_string("model: {velocity_gain: 2.0}");
  CHECK(model::ModelParameters::from_config(cfg, "model").velocity_gain == 2.0);
  cfg.set("model.velocity_damping", "0.5");
  CHECK_THROWS_WITH(model::ModelParameters::from_config(cfg, "model"),
                    Catch::Contains("model.velocity_damping") && Catch::Contains("out of range"));
}

TEST_CASE("plant forward velocity settles at gain/damping and moves along yaw") {
  plant::PlantSettings settings;
  plant::Plant p(settings);
  State x0 = State::Zero();
  x0(model::kPsi) = M_PI / 2;  // facing +y
  p.reset(x0);
  Control u = Control::Zero();
  u(model::kUf) = 0.5;
  for (int i = 0; i < 3000; ++i) p.step(u, 0.01);
  const double v_inf = 0.5 * 1.458 / 0.5092;
  CHECK(p.state()(model::kVx) == Approx(v_inf).epsilon(1e-6));
  CHECK(std::abs(p.state()(model::kX)) < 1e-6);
  CHECK(p.state()(model::kY) > 0.9 * v_inf * 25);
}

TEST_CASE("plant RK4 matches the closed-form velocity response") {
  plant::Plant p(plant::PlantSettings{});
  Control u = Control::Zero();
  u(model::kUs) = 1.0;
  for (int i = 0; i < 100; ++i) p.step(u, 0.01);  // 1 s
  const double a = -0.5092, b = 1.458;
  const double expected = -b / a * (1 - std::exp(a * 1.0));
  CHECK(p.state()(model::kVy) == Approx(expected).epsilon(1e-9));
  CHECK(p.time() == Approx(1.0));
}

TEST_CASE("plant actuation delay and input lag slow the response") {
  plant::PlantSettings settings;
  settings.actuation_delay_s = 0.1;
  plant::Plant delayed(settings);
  Control u = Control::Zero();
  u(model::kUz) = 1.0;
  for (int i = 0; i < 9; ++i) delayed.step(u, 0.01);
  CHECK(delayed.state()(model::kZ) == Approx(0.0).margin(1e-12));
  for (int i = 0; i < 11; ++i) delayed.step(u, 0.01);
  CHECK(delayed.state()(model::kZ) == Approx(0.1).epsilon(0.02));

  settings = plant::PlantSettings{};
  settings.input_lag_s = 0.5;
  plant::Plant lagged(settings);
  lagged.step(u, 0.5);
  CHECK(lagged.applied_input()(model::kUz) == Approx(1 - std::exp(-1.0)).epsilon(1e-9));
  CHECK(lagged.state()(model::kZ) < 0.5 * 0.5);
}

TEST_CASE("plant inputs are clamped to [-1 - 1] and noise is seeded") {
  plant::PlantSettings settings;
  settings.position_noise_m = 0.01;
  plant::Plant a(settings), b(settings);
  Control u = Control::Zero();
  u(model::kUz) = 5.0;
  a.step(u, 1.0);
  CHECK(a.state()(model::kZ) == Approx(1.0));
  b.step(u, 1.0);
  const auto pa = a.measure_pose();
  const auto pb = b.measure_pose();
  CHECK(pa.x == pb.x);
  CHECK(pa.x != 0.0);
  CHECK(std::abs(pa.z - 1.0) < 0.06);
}
