// Follow flights in-process (sim::FlightSimulator with a simulated target) on
// the lag + delay plant (0.15 s input lag, 50 ms actuation delay).
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "quadtrack/config/config.hpp"
#include "quadtrack/sim/flight/flight.hpp"

using namespace quadtrack;

namespace {

config::Config follow_preset(const std::string& base = "follow.yaml") {
  auto c = config::Config::from_file(std::string(QUADTRACK_SOURCE_DIR) + "/config/" + base);
  c.set("plant.input_lag_s", "0.15");
  c.set("plant.actuation_delay_s", "0.05");
  if (base != "follow.yaml") {  // a paper preset flying the follow mission of follow.yaml
    c.set("mission.type", "follow");
    c.set("mission.follow.max_speed_mps", "1.0");
    c.set("mission.follow.max_accel_mps2", "1.0");
    c.set("sim.target.enabled", "true");
    c.set("sim.flight.initial_state", "[0, 0, 1.5, 0, 0, 0]");
  }
  c.set("mission.duration_s", "60");
  return c;
}

sim::FlightResult fly(config::Config& c) {
  auto simulator = sim::FlightSimulator::from_config(c);
  c.reject_unknown({"control", "mission", "model", "plant", "sim.flight", "sim.target"});
  return simulator.run();
}

}  // namespace

TEST_CASE("follow flight - TPC and target feed-forward - RMS under 0.10 m at 0.2 m/s") {
  for (const char* path : {"random_walk", "ground_robot"}) {
    auto c = follow_preset();
    c.set("sim.target.path", path);
    const auto r = fly(c);
    INFO(path << ": RMS " << r.summary.target_rms_d_m << " max " << r.summary.target_max_d_m);
    // Measured over 60 s: random walk 0.050 / 0.141 m, ground robot 0.037 / 0.115 m.
    CHECK(r.summary.target_rms_d_m < 0.10);
    CHECK(r.summary.target_max_d_m < 0.25);
    CHECK(r.summary.hover_ticks == 0);
    CHECK(r.summary.abort_ticks == 0);
    CHECK(r.summary.target_mean_speed_mps > 0.1);
    CHECK(r.summary.fence_excess_m == 0.0);
  }
}

TEST_CASE("follow flight - the paper's TPC halves the lag of the plain NMPC on a random walk") {
  auto plain = follow_preset("square.yaml");
  auto paper = follow_preset("square-tpc.yaml");
  const auto a = fly(plain);
  const auto b = fly(paper);
  INFO("no TPC " << a.summary.target_rms_d_m << ", paper's TPC " << b.summary.target_rms_d_m);
  // Measured: 0.44 m without TPC, 0.23 m with it.
  CHECK(b.summary.target_rms_d_m < 0.6 * a.summary.target_rms_d_m);
  CHECK(a.summary.hover_ticks == 0);
  CHECK(b.summary.hover_ticks == 0);
}

TEST_CASE("follow flight - a target that leaves the geofence - the drone stops at the fence") {
  auto c = follow_preset();
  c.set("sim.target.path", "square");  // a square of 8 m from (-1, -1): far out of the +-3 m fence
  c.set("sim.target.square_side_m", "8");
  c.set("sim.target.start", "[-1, -1]");
  c.set("sim.target.speed_mps", "0.5");
  c.set("sim.flight.initial_state", "[-1, -1, 1.5, 0, 0, 0]");
  const auto r = fly(c);
  INFO("outside " << r.summary.target_outside_s << " s, drone excess " << r.summary.fence_excess_m);
  CHECK(r.summary.target_outside_s > 20.0);
  CHECK(r.summary.fence_excess_m == 0.0);
  // The reference itself stayed fence_margin_m (0.5 m) inside.
  double max_x = -1e9;
  for (const auto& row : r.rows) {
    REQUIRE(row.reference.w(0) <= 2.5 + 1e-9);
    REQUIRE(row.reference.w(1) <= 2.5 + 1e-9);
    max_x = std::max(max_x, row.x(0));
  }
  CHECK(max_x > 2.3);  // it did go to its fence box (2.5 m)
  CHECK(max_x < 3.0);
  CHECK(r.summary.hover_ticks == 0);
}

TEST_CASE("follow flight - a 2 m target jump moves the reference within the limits") {
  auto c = follow_preset();
  c.set("mission.follow.max_speed_mps", "0.5");
  c.set("mission.follow.max_accel_mps2", "0.5");
  c.set("sim.target.jump.at_s", "20");
  c.set("sim.target.jump.duration_s", "1000");
  c.set("sim.target.jump.offset_m", "[2, 0, 0]");
  c.set("sim.target.area_min_m", "[-1, -1]");  // the jumped target stays inside the fence
  c.set("sim.target.area_max_m", "[0.5, 1]");
  const auto r = fly(c);
  INFO("reference max speed " << r.summary.ref_max_speed_mps << " accel "
                              << r.summary.ref_max_accel_mps2);
  CHECK(r.summary.ref_max_speed_mps <= 0.5 + 1e-9);
  CHECK(r.summary.ref_max_accel_mps2 <= 0.5 + 1e-6);
  // The drone's own speed after the jump (estimated, vehicle frame): measured 0.64 m/s peak: the
  // NMPC and the TPC catch up on the reference, which itself keeps 0.5 m/s.
  double peak = 0;
  for (const auto& row : r.rows)
    if (row.t > 20.0) peak = std::max(peak, std::hypot(row.x(4), row.x(5)));
  INFO("drone peak speed " << peak);
  CHECK(peak < 0.75);
  CHECK(r.summary.hover_ticks == 0);
  // It follows again: the last 20 s near the jumped target.
  double sum = 0;
  int n = 0;
  for (const auto& row : r.rows)
    if (row.t > 40.0) {
      sum += row.d_m * row.d_m;
      ++n;
    }
  CHECK(std::sqrt(sum / n) < 0.10);
}

TEST_CASE("follow flight - the target lost - hold - then the reference asks to land") {
  auto c = follow_preset();
  c.set("sim.target.blackout.at_s", "10");
  c.set("sim.target.blackout.duration_s", "1000");
  c.set("mission.follow.lost_grace_s", "3");
  const auto r = fly(c);
  const double stale_s = 0.2;
  CHECK(r.summary.abort_ticks > 0);
  control::Target held = control::Target::Zero();
  double first_abort = -1, max_hold_motion = 0;
  for (const auto& row : r.rows) {
    if (row.t < 10.0 + stale_s + 0.5) {
      held = row.reference.w;
      continue;
    }
    max_hold_motion = std::max(max_hold_motion, (row.reference.w - held).head<3>().norm());
    if (row.reference.abort && first_abort < 0) first_abort = row.t;
  }
  CHECK(first_abort == Approx(10.0 + stale_s + 3.0).margin(0.05));
  CHECK(max_hold_motion < 0.02);  // it holds still (after braking from the target's speed)
}
