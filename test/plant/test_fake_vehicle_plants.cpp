// The fake drone's airframe flies either plant (plant.type): take-off, a
// progressive PCMD, flag-0 hover, and what navdata is given (the true tilt on
// the attitude plant, the applied input x euler_angle_max on the paper one).
#include <catch2/catch.hpp>
#include <cmath>

#include "quadtrack/config/config.hpp"
#include "quadtrack/sim/drone/fake_drone_vehicle.hpp"

using namespace quadtrack;

namespace {

sim::FakeVehicleSettings vehicle(const char* type) {
  const auto config = config::Config::from_string(std::string("plant: {type: ") + type + "}");
  return sim::FakeVehicleSettings::from_config(config, "sim.drone", "plant");
}

void step(sim::FakeVehicle& v, bool progressive, const model::Control& u, double seconds) {
  sim::VehicleInput in;
  in.takeoff = true;
  in.progressive = progressive;
  in.u = u;
  for (int i = 0; i < static_cast<int>(std::lround(seconds / 0.005)); ++i) v.step(in, 0.005);
}

}  // namespace

TEST_CASE("fake vehicle: either plant takes off - flies forward on PCMD - brakes on flag 0") {
  const char* type = GENERATE("paper", "attitude");
  INFO(type);
  sim::FakeVehicle v(vehicle(type));
  step(v, false, model::Control::Zero(), 3.0);  // the take-off (2.5 s), then hovering
  REQUIRE(v.mode() == sim::VehicleMode::kHovering);
  CHECK(v.truth().state(model::kZ) == Approx(1.0));
  model::Control forward = model::Control::Zero();
  forward(model::kUf) = 0.5;
  step(v, true, forward, 2.0);
  CHECK(v.mode() == sim::VehicleMode::kFlying);
  const double speed = v.truth().state(model::kVx);
  CHECK(speed > 0.3);
  CHECK(v.truth().state(model::kX) > 0.2);
  // Navdata's tilt: forward (the controller's sign) at about half of euler_angle_max.
  CHECK(v.truth().navdata.tilt_forward_rad == Approx(0.5 * 0.2094).epsilon(0.05));
  step(v, false, model::Control::Zero(), 2.0);
  CHECK(v.mode() == sim::VehicleMode::kHovering);
  CHECK(std::abs(v.truth().state(model::kVx)) < 0.05 * speed);
}

TEST_CASE("fake vehicle: the attitude plant's tilt per PCMD follows the CONFIG sent") {
  sim::FakeVehicle v(vehicle("attitude"));
  step(v, false, model::Control::Zero(), 3.0);
  sim::FakeDroneLimits limits = v.limits();
  limits.euler_angle_max = 0.1;
  v.set_limits(limits);
  model::Control forward = model::Control::Zero();
  forward(model::kUf) = 1.0;
  step(v, true, forward, 1.0);
  CHECK(v.truth().navdata.tilt_forward_rad == Approx(0.1).epsilon(0.01));
}
