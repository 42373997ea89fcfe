// mission.type identify: the excitation flight stays inside the geofence and
// returns to its start point, as a reference and flown in closed loop.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/identify_reference.hpp"
#include "quadtrack/control/mission.hpp"
#include "quadtrack/sim/flight/flight.hpp"

using namespace quadtrack;
using control::IdentifyReference;
using control::IdentifySettings;

namespace {
config::Config preset(const std::string& name) {
  return config::Config::from_file(std::string(QUADTRACK_SOURCE_DIR) + "/config/" + name);
}
}  // namespace

TEST_CASE("identify reference - each axis in turn inside the fence and back at the start") {
  IdentifySettings s;
  s.start = control::Target(0.5, -0.5, 1.5, 0.2);
  const IdentifyReference ref(s);
  const double slot = s.axis_duration_s();
  CHECK(s.duration_s() == Approx(4 * (5 * s.hold_s + s.chirp_s) + s.hold_s));
  const auto box = s.fence.shrunk(s.fence_margin_m);
  double reach[4] = {0, 0, 0, 0};
  for (double t = -1.0; t <= s.duration_s() + 2.0; t += 0.001) {
    const auto r = ref.sample(t);
    REQUIRE(r.w.allFinite());
    REQUIRE(r.w_dot.allFinite());
    REQUIRE(box.contains(r.w.head<3>()));
    // Only the axis of this slot moves.
    const int axis = t > 0 && t < 4 * slot ? static_cast<int>(t / slot) : -1;
    for (int i = 0; i < 4; ++i) {
      const double off = std::abs(r.w(i) - s.start(i));
      if (i != axis) REQUIRE(off == 0.0);
      reach[i] = std::max(reach[i], off);
    }
    CHECK(r.finished == (t >= s.duration_s()));
  }
  // Each axis is stepped to its full amplitude...
  CHECK(reach[0] == Approx(s.step_m));
  CHECK(reach[1] == Approx(s.step_m));
  CHECK(reach[2] == Approx(s.step_z_m));
  CHECK(reach[3] == Approx(s.step_yaw_rad));
  // ... and every slot begins and ends at the start point.
  for (int axis = 0; axis <= 4; ++axis) {
    CHECK((ref.sample(axis * slot + 1e-6).w - s.start).norm() < 1e-9);
    CHECK((ref.sample(axis * slot - 1e-6).w - s.start).norm() < 1e-3);
  }
  // The chirp's w_dot is the derivative of its w.
  const double tc = 5.5 * s.hold_s + 1.0;
  const double num = (ref.sample(tc + 1e-5).w(0) - ref.sample(tc - 1e-5).w(0)) / 2e-5;
  CHECK(ref.sample(tc).w_dot(0) == Approx(num).margin(1e-4));
  CHECK(std::abs(num) > 0.01);
  // The segment changes at each step (the TPC resets its integrator there).
  CHECK(ref.sample(0.5).segment != ref.sample(1.5).segment);
}

TEST_CASE("identify settings - a flight that would leave the fence is a config error") {
  auto cfg = preset("identify.yaml");
  CHECK_NOTHROW(control::MissionSettings::from_config(cfg, "mission"));
  cfg.set("mission.identify.start", "[2.5, 0, 1.5]");  // 2.5 + 0.4 > 3 - 0.3
  CHECK_THROWS_WITH(control::MissionSettings::from_config(cfg, "mission"),
                    Catch::Contains("mission.identify.step_m") && Catch::Contains("geofence"));
  cfg.set("mission.identify.start", "[0, 0, 0.0]");  // 0 - 0.25 < -0.5 + 0.3
  CHECK_THROWS_WITH(control::MissionSettings::from_config(cfg, "mission"),
                    Catch::Contains("mission.identify.step_z_m"));
  cfg.set("mission.identify.start", "[0, 0, 1.5]");
  cfg.set("mission.identify.chirp_hz", "[1.0, 0.5]");
  CHECK_THROWS_WITH(control::MissionSettings::from_config(cfg, "mission"),
                    Catch::Contains("mission.identify.chirp_hz"));
  // Not an identify mission: its keys are read (typos caught) but the fence is not judged.
  auto hover = preset("identify.yaml");
  hover.set("mission.type", "hover");
  hover.set("mission.identify.start", "[2.9, 0, 1.5]");
  CHECK_NOTHROW(control::MissionSettings::from_config(hover, "mission"));
}

TEST_CASE("identify flight - the drone stays inside the geofence and comes back to the start") {
  // A drone unlike the model (2x the gain, 0.1 s delay, 0.1 s lag), flown by
  // the preset's gentle NMPC; the measured pose is the plant's (no noise).
  for (const char* gain : {"1.458", "2.916"}) {
    CAPTURE(gain);
    auto cfg = preset("identify.yaml");
    cfg.set("plant.model.velocity_gain", gain);
    cfg.set("plant.actuation_delay_s", "0.1");
    cfg.set("plant.input_lag_s", "0.1");
    auto simulator = sim::FlightSimulator::from_config(cfg);
    const auto r = simulator.run();
    const auto& s = control::MissionSettings::from_config(cfg, "mission").identify;
    const auto fence = s.fence;
    double reach = 0;
    for (const auto& row : r.rows) {
      REQUIRE(row.result == control::ControlResult::kOk);
      REQUIRE(row.has_measured_pose);
      const Eigen::Vector3d p(row.measured_pose.x, row.measured_pose.y, row.measured_pose.z);
      REQUIRE(fence.contains(p));
      reach = std::max(reach, (p - s.start.head<3>()).cwiseAbs().maxCoeff());
    }
    CHECK(reach > 0.15);  // it did move
    CHECK(reach < s.step_m + s.fence_margin_m);
    const auto& last = r.rows.back();
    const Eigen::Vector3d end(last.measured_pose.x, last.measured_pose.y, last.measured_pose.z);
    CHECK((end - s.start.head<3>()).norm() < 0.05);
    CHECK(std::abs(last.measured_pose.psi - s.start(3)) < 0.05);
    CHECK(last.reference.finished);
  }
}
