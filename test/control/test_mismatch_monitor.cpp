// The in-flight model check (control/mismatch_monitor.hpp): the measured
// horizontal gain against the model's, one warning per episode.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <string>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/mismatch_monitor.hpp"
#include "quadtrack/sim/flight/flight.hpp"

using namespace quadtrack;
using control::MismatchInput;
using control::MismatchMonitor;
using control::MismatchSettings;
using control::MismatchStatus;

namespace {

// A drone written here, not the project's plant: dv/dt = damping v + gain
// u(t - delay) per vehicle axis, explicit Euler at 1 kHz, flown open loop by
// two incommensurate sines at 100 Hz, the pose seen every tick, yaw turned
// slowly so the vehicle and world frames differ.
struct Drone {
  double gain, damping, delay_s;
  double x = 0, y = 0, vf = 0, vs = 0, psi = 0.3;
};

struct Run {
  int valid_ticks = 0;
  int warnings = 0;
  double first_warning_t = -1;
  double last_ratio = 0;
  bool last_valid = false;
};

model::Control command(double t, double scale) {
  model::Control u = model::Control::Zero();
  u(0) = scale * 0.5 * std::sin(2.0 * M_PI * 0.4 * t);
  u(1) = scale * 0.4 * std::sin(2.0 * M_PI * 0.27 * t + 1.0);
  return u;
}

Run fly(MismatchMonitor& monitor, Drone d, double seconds, double scale = 1.0,
        double inactive_from = 1e9, double inactive_to = -1, double noise_m = 0.0) {
  Run out;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, noise_m > 0 ? noise_m : 1.0);
  int valid_ticks = 0;
  const double dt = 0.01, h = 0.001;
  for (int k = 0; k * dt <= seconds; ++k) {
    const double t = k * dt;
    MismatchInput in;
    in.t_s = t;
    in.active = !(t >= inactive_from && t < inactive_to);
    in.has_pose = true;
    in.pose = {t, d.x, d.y, 1.5, d.psi};
    if (noise_m > 0) {
      in.pose.x += noise(rng);
      in.pose.y += noise(rng);
    }
    in.u = in.active ? command(t, scale) : model::Control::Zero();
    MismatchStatus st;
    monitor.update(in, st);
    if (st.warn) {
      ++out.warnings;
      if (out.first_warning_t < 0) out.first_warning_t = t;
    }
    out.last_valid = st.valid;
    valid_ticks += st.valid ? 1 : 0;
    out.last_ratio = st.gain_ratio;
    out.valid_ticks = valid_ticks;
    for (int j = 0; j < 10; ++j) {
      const double ts = t + j * h - d.delay_s;
      const model::Control u = in.active && ts >= 0 ? command(ts, scale) : model::Control::Zero();
      const double c = std::cos(d.psi), s = std::sin(d.psi);
      d.x += (c * d.vf - s * d.vs) * h;
      d.y += (s * d.vf + c * d.vs) * h;
      d.vf += (d.damping * d.vf + d.gain * u(0)) * h;
      d.vs += (d.damping * d.vs + d.gain * u(1)) * h;
      d.psi += 0.02 * h;
    }
  }
  return out;
}

}  // namespace

TEST_CASE("mismatch - the model's own drone is not off and its ratio is 1") {
  MismatchMonitor monitor({}, model::ModelParameters{});
  const Run r = fly(monitor, {1.458, -0.5092, 0.0}, 40);
  CHECK(r.warnings == 0);
  REQUIRE(r.last_valid);
  CHECK(r.last_ratio == Approx(1.0).margin(0.03));
}

TEST_CASE("mismatch - twice the gain warns once after hold_s with the ratio") {
  MismatchSettings s;
  MismatchMonitor monitor(s, model::ModelParameters{});
  const Run r = fly(monitor, {2 * 1.458, -0.5092, 0.0}, 50);
  CHECK(r.warnings == 1);  // once, not every tick it stays off
  CHECK(r.first_warning_t >= s.hold_s);
  CHECK(r.first_warning_t < 10.0);
  REQUIRE(r.last_valid);
  CHECK(r.last_ratio == Approx(2.0).margin(0.06));
  // Half the gain too, and with the 0.1 s of a real drone's delay.
  MismatchMonitor half(s, model::ModelParameters{});
  const Run h = fly(half, {0.5 * 1.458, -0.5092, 0.1}, 30);
  CHECK(h.warnings == 1);
  CHECK(h.last_ratio == Approx(0.5).margin(0.06));
  // 0.1 s of delay alone on the model's gain is not a gain mismatch.
  MismatchMonitor delayed(s, model::ModelParameters{});
  const Run d = fly(delayed, {1.458, -0.5092, 0.1}, 30);
  CHECK(d.warnings == 0);
  CHECK(d.last_ratio == Approx(1.0).margin(0.1));
}

TEST_CASE("mismatch - reminders at most every repeat_s and hovering ends an episode") {
  MismatchSettings s;
  s.repeat_s = 10;
  MismatchMonitor monitor(s, model::ModelParameters{});
  const Run r = fly(monitor, {2 * 1.458, -0.5092, 0.0}, 32);
  CHECK(r.warnings == 3);  // at t0, t0 + 10, t0 + 20 (t0 in [hold_s, 2 s])
  // Off, then hovering (inactive: the drone's own hover, nothing judged) from
  // 20 to 50 s, and off again: a second warning hold_s after flying resumes.
  s.repeat_s = 30;
  MismatchMonitor again(s, model::ModelParameters{});
  const Run q = fly(again, {2 * 1.458, -0.5092, 0.0}, 70, 1.0, 20, 50);
  CHECK(q.warnings == 2);
  // Commands too small to judge anything: never valid, never a warning.
  MismatchMonitor still(s, model::ModelParameters{});
  const Run z = fly(still, {4 * 1.458, -0.5092, 0.0}, 30, 0.01);
  CHECK_FALSE(z.last_valid);
  CHECK(z.warnings == 0);
  // Disabled: nothing.
  MismatchSettings off;
  off.enabled = false;
  MismatchMonitor disabled(off, model::ModelParameters{});
  const Run n = fly(disabled, {4 * 1.458, -0.5092, 0.0}, 30);
  CHECK(n.warnings == 0);
  CHECK_FALSE(n.last_valid);
}

TEST_CASE("mismatch - the controller reports it in flight (square-best on a 2x plant)") {
  for (const char* gain : {"1.458", "2.916"}) {
    CAPTURE(gain);
    auto cfg = config::Config::from_file(std::string(QUADTRACK_SOURCE_DIR) +
                                         "/config/square-best.yaml");
    cfg.set("plant.model.velocity_gain", gain);
    cfg.set("plant.actuation_delay_s", "0.1");
    cfg.set("mission.duration_s", "30");
    auto simulator = sim::FlightSimulator::from_config(cfg);
    const auto r = simulator.run();
    int warnings = 0;
    double ratio = 0;
    for (const auto& row : r.rows) {
      warnings += row.mismatch.warn ? 1 : 0;
      if (row.mismatch.warn) ratio = row.mismatch.gain_ratio;
    }
    if (std::string(gain) == "1.458") {
      CHECK(warnings == 0);
    } else {
      CHECK(warnings == 1);
      CHECK(ratio > 1.5);
      CHECK(ratio < 2.5);
    }
  }
}

TEST_CASE("mismatch - noise with little excitation gives no verdict and no warning") {
  // 1 cm of mocap noise on gentle commands: the velocity changes are excited
  // above the floor, but the ratio's scatter is far above 20 %: never judged.
  MismatchMonitor monitor({}, model::ModelParameters{});
  const Run r = fly(monitor, {1.458, -0.5092, 0.0}, 40, 0.3, 1e9, -1, 0.01);
  CHECK(r.valid_ticks == 0);
  CHECK(r.warnings == 0);
}
