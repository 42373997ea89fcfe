// The attitude plant on its own: each PCMD axis moves the vehicle the right way
// with tum_ardrone's published time constants (c1 = 0.58, c3 = 10, c5 = 10,
// c7 = 1.4 1/s), the delay holds everything back, and flag 0 brakes.
#include <catch2/catch.hpp>
#include <cmath>

#include "quadtrack/config/config.hpp"
#include "quadtrack/plant/attitude_plant.hpp"
#include "quadtrack/plant/plant.hpp"

using namespace quadtrack;
using model::Control;
using model::State;
using plant::AttitudePlant;

namespace {

// No delay, no noise, no mocap latency: the bare dynamics.
plant::PlantSettings bare() {
  plant::PlantSettings s;
  s.type = plant::PlantType::kAttitude;
  s.actuation_delay_s = 0.0;
  s.attitude.mocap_latency_s = 0.0;
  s.attitude.velocity_noise_m_s = 0.0;
  s.attitude.angle_noise_rad = 0.0;
  return s;
}

void fly(plant::VehiclePlant& p, const Control& u, double seconds) {
  const int ticks = static_cast<int>(std::lround(seconds / 0.01));
  for (int i = 0; i < ticks; ++i) p.step(u, 0.01);
}

Control axis(int index, double value) {
  Control u = Control::Zero();
  u(index) = value;
  return u;
}

// Two first-order lags in series (rates a, b) to a unit step, at time t.
double cascade(double a, double b, double t) {
  return 1.0 - (a * std::exp(-b * t) - b * std::exp(-a * t)) / (a - b);
}

}  // namespace

TEST_CASE("attitude plant: pitch step tilts with c3 and accelerates forward with c1 and c2") {
  AttitudePlant p(bare());
  const double u = 0.2;  // a small tilt: sin(tilt) = tilt to 3e-4
  const double tilt = u * p.limits().euler_angle_max;
  fly(p, axis(model::kUf, u), 0.1);  // one tilt time constant
  CHECK(p.full_state()(AttitudePlant::kTiltF) == Approx(tilt * (1 - std::exp(-1.0))).epsilon(1e-6));
  CHECK(p.full_state()(AttitudePlant::kTiltL) == 0.0);
  fly(p, axis(model::kUf, u), 1.9);  // t = 2 s
  const double v_inf = 17.8 * std::sin(tilt);
  CHECK(p.state()(model::kVx) == Approx(v_inf * cascade(0.58, 10.0, 2.0)).epsilon(1e-3));
  CHECK(p.state()(model::kVy) == Approx(0.0).margin(1e-12));
  CHECK(p.state()(model::kX) > 0.0);
  fly(p, axis(model::kUf, u), 18.0);
  CHECK(p.state()(model::kVx) == Approx(v_inf).epsilon(1e-3));
  // Navdata: the true tilt, forward positive in the controller's frame.
  CHECK(p.measure_navdata().tilt_forward_rad == Approx(tilt).epsilon(1e-9));
}

TEST_CASE("attitude plant: roll step moves left - turned by yaw into the world") {
  AttitudePlant p(bare());
  State x0 = State::Zero();
  x0(model::kPsi) = M_PI / 2;  // facing +y: the vehicle's left is world -x
  p.reset(x0);
  fly(p, axis(model::kUs, 0.2), 3.0);
  CHECK(p.state()(model::kVy) > 0.0);
  CHECK(p.state()(model::kVx) == Approx(0.0).margin(1e-9));
  CHECK(p.state()(model::kX) < -0.1);
  CHECK(std::abs(p.state()(model::kY)) < 1e-9);
  CHECK(p.measure_navdata().tilt_left_rad > 0.0);
}

TEST_CASE("attitude plant: gaz and yaw steps follow c7 and c5 at the limits sent") {
  AttitudePlant p(bare());
  plant::PlantLimits limits;
  limits.control_vz_max = 1.0;
  limits.control_yaw = 2.0;
  p.set_limits(limits);
  fly(p, axis(model::kUz, 0.5), 1.0);
  CHECK(p.full_state()(AttitudePlant::kVz) == Approx(0.5 * (1 - std::exp(-1.4))).epsilon(1e-6));
  CHECK(p.state()(model::kZ) > 0.0);
  AttitudePlant q(bare());
  q.set_limits(limits);
  fly(q, axis(model::kUpsi, -0.5), 0.1);
  CHECK(q.full_state()(AttitudePlant::kR) == Approx(-1.0 * (1 - std::exp(-1.0))).epsilon(1e-6));
  CHECK(q.state()(model::kPsi) < 0.0);
}

TEST_CASE("attitude plant: euler_angle_max and the gain scale set the acceleration per PCMD") {
  const auto fly_full = [](double euler_max, double scale, double seconds) {
    plant::PlantSettings s = bare();
    s.velocity_gain_scale = scale;
    AttitudePlant p(s);
    plant::PlantLimits limits;
    limits.euler_angle_max = euler_max;
    p.set_limits(limits);
    fly(p, axis(model::kUf, 1.0), seconds);
    return p.state()(model::kVx);
  };
  // The steady speed is c2 sin(tilt) x the scale.
  CHECK(fly_full(0.2094, 1.0, 25.0) == Approx(17.8 * std::sin(0.2094)).epsilon(1e-4));
  CHECK(fly_full(0.1047, 2.0, 25.0) == Approx(2 * 17.8 * std::sin(0.1047)).epsilon(1e-4));
  // And the speed at 1 s is the cascade of the tilt lag and c1 (sin(tilt) ~ tilt
  // within 0.7 % at 12 degrees): the gain per PCMD is c1 c2 sin(12 deg) = 2.15 m/s^2,
  // 1.47x eq. (3)'s 1.458.
  CHECK(fly_full(0.2094, 1.0, 1.0) ==
        Approx(17.8 * std::sin(0.2094) * cascade(0.58, 10.0, 1.0)).epsilon(0.01));
}

TEST_CASE("attitude plant: the default control delay holds a command back 100 ms") {
  plant::PlantSettings s = bare();
  s.actuation_delay_s = 0.1;
  AttitudePlant p(s);
  fly(p, axis(model::kUf, 1.0), 0.09);
  CHECK(p.full_state()(AttitudePlant::kTiltF) == 0.0);
  fly(p, axis(model::kUf, 1.0), 0.03);
  CHECK(p.full_state()(AttitudePlant::kTiltF) > 0.0);
  // And from a config: attitude means 100 ms unless told.
  const auto config = config::Config::from_string("plant: {type: attitude}");
  CHECK(plant::PlantSettings::from_config(config, "plant").actuation_delay_s == 0.1);
  CHECK(plant::PlantSettings::from_config(config::Config(), "plant").actuation_delay_s == 0.0);
}

TEST_CASE("attitude plant: flag 0 brakes with the drone's own velocity hold") {
  const auto after = [](bool hover) {
    AttitudePlant p(bare());
    State x0 = State::Zero();
    x0(model::kVx) = 0.5;
    x0(model::kVy) = -0.3;
    p.reset(x0);
    for (int i = 0; i < 150; ++i) {  // 1.5 s
      if (hover) {
        p.hover(0.01);
      } else {
        p.step(Control::Zero(), 0.01);
      }
    }
    return p.state();
  };
  const State braked = after(true), coasting = after(false);
  const double v0 = std::hypot(0.5, 0.3);
  // Coasting (level, u = 0) only drag acts: exp(-0.58 * 1.5) = 0.42 of the speed is left.
  CHECK(std::hypot(coasting(model::kVx), coasting(model::kVy)) ==
        Approx(v0 * std::exp(-0.58 * 1.5)).epsilon(1e-6));
  CHECK(std::hypot(braked(model::kVx), braked(model::kVy)) < 0.1 * v0);
  CHECK(braked(model::kX) < coasting(model::kX));
}

TEST_CASE("attitude plant: mocap reports the pose of mocap_latency_s ago - navdata is noisy") {
  plant::PlantSettings s = bare();
  s.attitude.mocap_latency_s = 0.05;
  AttitudePlant p(s);
  State x0 = State::Zero();
  x0(model::kVx) = 1.0;
  p.reset(x0);
  fly(p, Control::Zero(), 0.5);
  AttitudePlant truth(bare());
  truth.reset(x0);
  fly(truth, Control::Zero(), 0.45);
  CHECK(p.measure_pose().x == Approx(truth.state()(model::kX)).epsilon(1e-9));
  CHECK(p.measure_pose().x < p.state()(model::kX));

  s.attitude.velocity_noise_m_s = 0.05;
  AttitudePlant noisy(s);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < 2000; ++i) {
    const double v = noisy.measure_navdata().vx_m_s;
    sum += v;
    sum2 += v * v;
  }
  CHECK(std::abs(sum / 2000) < 0.005);
  CHECK(std::sqrt(sum2 / 2000) == Approx(0.05).epsilon(0.1));
}

TEST_CASE("plant.type picks the plant - a bad one names the key") {
  const auto attitude =
      config::Config::from_string("plant: {type: attitude, velocity_gain_scale: 2}");
  const auto s = plant::PlantSettings::from_config(attitude, "plant");
  CHECK(s.type == plant::PlantType::kAttitude);
  CHECK(s.velocity_gain_scale == 2.0);
  CHECK(dynamic_cast<AttitudePlant*>(plant::make_plant(s).get()) != nullptr);
  CHECK(dynamic_cast<plant::Plant*>(plant::make_plant(plant::PlantSettings{}).get()) != nullptr);
  const auto bad = config::Config::from_string("plant: {type: tum}");
  CHECK_THROWS_WITH(plant::PlantSettings::from_config(bad, "plant"), Catch::Contains("plant.type"));
}

TEST_CASE("paper plant: the gain scale and the limits scale eq. (3)'s gains") {
  plant::PlantSettings s;
  s.velocity_gain_scale = 2.0;
  plant::Plant p(s);
  CHECK(p.parameters().velocity_gain == Approx(2 * 1.458));
  plant::PlantLimits limits;
  limits.euler_angle_max = 2 * 0.2094;
  p.set_limits(limits);
  CHECK(p.parameters().velocity_gain == Approx(4 * 1.458));
  CHECK(p.parameters().climb_gain == Approx(1.0));
}
