// Latency compensation (control.estimator.latency_compensation_s = L): the
// estimate is predicted to t + L, so the reference and the preview must be
// taken at t + L too (issue 19: sampled at t, the vehicle trailed w by v L), and
// the d the controller reports is the measured pose against w at its time,
// not the prediction.
#include <catch2/catch.hpp>
#include <cmath>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/constant_velocity_reference.hpp"
#include "quadtrack/control/controller.hpp"
#include "quadtrack/sim/flight/flight.hpp"

using namespace quadtrack;
using namespace quadtrack::control;
using model::State;

namespace {

std::unique_ptr<Reference> ramp() {
  return std::make_unique<ConstantVelocityReference>(Target(0, 0, 1.5, 0), Target(0.2, 0, 0, 0));
}

}  // namespace

TEST_CASE("latency compensation: the reference and the preview are at the predicted time") {
  const double lead = GENERATE(0.0, 0.1, 0.2);
  INFO("L = " << lead);
  ControllerSettings settings;
  settings.estimator.latency_compensation_s = lead;
  settings.preview = true;
  Controller controller(settings, ramp());
  ControllerOutput out;
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.01 * k;
    ControllerInput in;
    in.t_s = t;
    in.has_pose = true;
    in.pose = {t, 0.2 * t - 0.05, 0.01, 1.5, 0};  // 5 cm behind, 1 cm off to the side
    in.has_velocity = true;
    in.velocity = {t, 0.2, 0};
    controller.update(in, out);
  }
  const double t = 2.0;
  CHECK(out.reference.w(0) == Approx(0.2 * (t + lead)).epsilon(1e-9));
  REQUIRE(controller.previewed_last_tick());
  // The preview's first point is w(t + L) plus the TPC's shift (x, y only here).
  const auto& first = controller.preview().targets();
  CHECK(first.x_des[0](0) - out.tpc.shift(0) == Approx(0.2 * (t + lead)).epsilon(1e-9));
  // d: the measured pose against w at the pose's time, whatever L.
  CHECK(out.d_m == Approx(std::hypot(0.05, 0.01)).epsilon(1e-9));
}

TEST_CASE(
    "latency compensation: flown against its own delay the vehicle is on w and not v L behind") {
  // The paper plant (the controller's own model) behind a 200 ms actuation
  // delay, compensated exactly: what is left is the controller's, not v L = 4 cm.
  const auto flight = [](double lead) {
    auto config =
        config::Config::from_file(std::string(QUADTRACK_SOURCE_DIR) + "/config/square-best.yaml");
    config.set("plant.actuation_delay_s", "0.2");
    config.set("control.estimator.latency_compensation_s", std::to_string(lead));
    config.set("mission.duration_s", "40");
    auto simulator = sim::FlightSimulator::from_config(config);
    return simulator.run().summary;
  };
  const auto compensated = flight(0.2);
  INFO("true RMS / max " << compensated.true_rms_d_m << " / " << compensated.true_max_d_m
                         << ", reported RMS " << compensated.rms_d_m);
  CHECK(compensated.true_rms_d_m < 0.015);
  // The reported d is the measured one: here mocap is exact, so it is the truth.
  CHECK(compensated.rms_d_m == Approx(compensated.true_rms_d_m).epsilon(1e-6));
  CHECK(compensated.hover_ticks == 0);
}
