// Mission preview (control.nmpc.preview): the NMPC's target along the horizon
// is the mission's own reference at t + tau.
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/controller.hpp"
#include "quadtrack/control/path_reference.hpp"
#include "quadtrack/control/preview.hpp"
#include "quadtrack/plant/plant.hpp"
#include "quadtrack/sim/flight/flight.hpp"
#include "support/allocation_counter.hpp"

using namespace quadtrack;
using namespace quadtrack::control;
using model::State;

namespace {

sim::FlightResult fly(sim::FlightSimulator& simulator, double duration_s) {
  return simulator.run(duration_s);
}

sim::FlightSimulator simulator(const std::string& preset, const std::vector<std::string>& sets) {
  auto cfg = config::Config::from_file(std::string(QUADTRACK_SOURCE_DIR) + "/config/" + preset);
  for (const auto& s : sets) cfg.set_assignment(s);
  auto sim = sim::FlightSimulator::from_config(cfg);
  cfg.reject_unknown({"control", "mission", "model", "plant", "sim.flight"});
  return sim;
}

const std::vector<std::string> kFeedforward{"control.nmpc.feedforward_velocity=true",
                                            "control.nmpc.feedforward_input=true",
                                            "control.nmpc.feedforward_target_motion=true"};

// Max d within [t0, t1).
double max_d(const sim::FlightResult& r, double t0, double t1) {
  double m = 0;
  for (const auto& row : r.rows) {
    if (row.mission_t >= t0 && row.mission_t < t1) m = std::max(m, row.d_m);
  }
  return m;
}

// A target known only as it comes (as a live target from mocap would be).
class LiveReference final : public Reference {
 public:
  ReferenceSample sample(double t) const override {
    ReferenceSample s;
    s.w = Target(0.2 * t, 0, 1.5, 0);
    s.w_dot = Target(0.2, 0, 0, 0);
    return s;
  }
  const char* name() const override { return "live"; }
};

ControllerInput pose_input(const State& x, double t) {
  ControllerInput in;
  in.t_s = t;
  in.has_pose = true;
  in.pose = {t, x(0), x(1), x(2), x(3)};
  in.has_velocity = true;
  in.velocity = {t, x(4), x(5)};
  return in;
}

}  // namespace

TEST_CASE("StageTargets: exact at its samples - linear between - the end held") {
  StageTargets targets(3);
  targets.count = 3;
  targets.dtau = 0.5;
  for (int j = 0; j < 3; ++j) {
    targets.x_des[static_cast<std::size_t>(j)] = State::Constant(j * 2.0);
    targets.u_ref[static_cast<std::size_t>(j)] = model::Control::Constant(-j * 1.0);
  }
  CHECK(targets.x_des_at(0.0)(0) == 0.0);
  CHECK(targets.x_des_at(0.5)(0) == Approx(2.0));
  CHECK(targets.x_des_at(0.75)(3) == Approx(3.0));
  CHECK(targets.x_des_at(1.0)(5) == Approx(4.0));
  CHECK(targets.x_des_at(7.0)(0) == Approx(4.0));
  CHECK(targets.u_ref_at(0.25)(1) == Approx(-0.5));
  CHECK(targets.all_finite());
  targets.x_des[1](2) = std::nan("");
  CHECK_FALSE(targets.all_finite());
  targets.dtau = 0;  // a zero horizon (the cold start): every stage at tau = 0
  CHECK(targets.u_ref_at(0.9)(0) == 0.0);
}

TEST_CASE("preview: the NMPC's stage targets are the mission's reference at t + tau_i") {
  // Just before the first corner (7.5 s), so the horizon straddles it; TPC on,
  // so every point carries the same shift.
  auto sim = simulator("square-tpc.yaml", [] {
    auto s = kFeedforward;
    s.push_back("control.nmpc.preview=true");
    return s;
  }());
  const auto r = fly(sim, 7.0);
  const Controller& controller = sim.controller();
  const ControllerOutput& last = r.rows.back();
  REQUIRE(controller.previewed_last_tick());
  const StageTargets& targets = controller.preview().targets();
  const int steps = controller.settings().nmpc.steps;
  REQUIRE(targets.count == steps + 1);
  // The solver's stage i is at tau_i = i T(t) / N: the preview's sample i.
  CHECK(targets.dtau * steps == Approx(controller.solver().horizon()).epsilon(1e-12));
  CHECK(controller.solver().horizon() > 0.99);
  const model::ModelParameters& m = controller.settings().nmpc.model;
  int past_corner = 0;
  for (int j = 0; j <= steps; ++j) {
    const double tau = j * targets.dtau;
    const ReferenceSample w = controller.mission().sample(last.mission_t + tau);
    const State& x_des = targets.x_des[static_cast<std::size_t>(j)];
    INFO("stage " << j << " at tau = " << tau);
    for (int c = 0; c < 3; ++c) CHECK(x_des(c) == Approx(w.w(c) + last.tpc.shift(c)).margin(1e-12));
    // Velocity feed-forward of the reference's own derivative there (psi ~ 0 here).
    const double c = std::cos(last.x(model::kPsi)), s = std::sin(last.x(model::kPsi));
    CHECK(x_des(model::kVx) == Approx(c * w.w_dot(0) + s * w.w_dot(1)).margin(1e-12));
    CHECK(x_des(model::kVy) == Approx(-s * w.w_dot(0) + c * w.w_dot(1)).margin(1e-12));
    CHECK(targets.u_ref[static_cast<std::size_t>(j)](model::kUs) ==
          Approx(-m.velocity_damping * x_des(model::kVy) / m.velocity_gain).margin(1e-12));
    past_corner += w.segment == 1;
  }
  CHECK(past_corner > 0);  // the horizon does see the corner
  CHECK(last.x_des(model::kX) == Approx(targets.x_des[0](model::kX)));
}

TEST_CASE("preview: at every corner of the square the error falls below the run without it") {
  for (const std::string preset : {"square.yaml", "square-tpc.yaml"}) {
    auto without = simulator(preset, kFeedforward);
    auto with_sets = kFeedforward;
    with_sets.push_back("control.nmpc.preview=true");
    auto with = simulator(preset, with_sets);
    const auto a = fly(without, 35.0);
    const auto b = fly(with, 35.0);
    CHECK(b.summary.solver_faults == 0);
    CHECK(b.summary.hover_ticks == 0);
    CHECK(b.summary.max_abs_u <= 1.0 + 1e-9);
    for (const double corner : {7.5, 15.0, 22.5, 30.0}) {
      const double before = max_d(a, corner - 1.0, corner + 4.0);
      const double after = max_d(b, corner - 1.0, corner + 4.0);
      INFO(preset << ": corner at " << corner << " s: max d " << before << " m without preview, "
                  << after << " m with");
      CHECK(after < 0.8 * before);
    }
    INFO(preset << ": RMS d " << a.summary.rms_d_m << " -> " << b.summary.rms_d_m);
    CHECK(b.summary.rms_d_m < a.summary.rms_d_m);
  }
}

TEST_CASE("preview: hold and a target not known in advance keep the single target") {
  ControllerSettings settings;
  settings.preview = true;
  settings.feedforward_velocity = true;
  settings.tpc.enabled = false;
  {
    Controller controller(settings, std::make_unique<LiveReference>());
    ControllerOutput out;
    for (int k = 0; k < 5; ++k)
      controller.update(pose_input(State(0, 0, 1.5, 0, 0, 0), k * 0.01), out);
    CHECK(out.result == ControlResult::kOk);
    CHECK_FALSE(controller.previewed_last_tick());
  }
  Controller controller(settings, std::make_unique<PathReference>(
                                      PathReference::square(1.5, 0.2, 1.5, 0, 0, 0, false, 1)));
  ControllerOutput out;
  controller.update(pose_input(State(0, 0, 1.5, 0, 0, 0), 0.0), out);
  CHECK(controller.previewed_last_tick());
  auto hold = pose_input(State(0, 0, 1.5, 0, 0, 0), 0.01);
  hold.hold = true;
  hold.hold_target = Target(0.5, 0, 1.5, 0);
  controller.update(hold, out);
  CHECK(out.result == ControlResult::kOk);
  CHECK_FALSE(controller.previewed_last_tick());
  CHECK(out.x_des(model::kX) == 0.5);
}

TEST_CASE("preview: Controller::update allocates nothing per tick") {
  ControllerSettings settings;
  settings.preview = true;
  settings.feedforward_velocity = true;
  settings.feedforward_input = true;
  Controller controller(settings, std::make_unique<PathReference>(
                                      PathReference::square(1.5, 0.2, 1.5, 0, 0, 0, false, 0)));
  plant::Plant plant(plant::PlantSettings{}, State(0, 0, 1.5, 0, 0, 0));
  ControllerOutput out;
  int k = 0;
  for (; k < 10; ++k) {
    controller.update(pose_input(plant.state(), k * 0.01), out);
    plant.step(out.u, 0.01);
  }
  const long before = quadtrack::test::allocation_count();
  int previewed = 0;
  for (; k < 3100; ++k) {  // every corner
    controller.update(pose_input(plant.state(), k * 0.01), out);
    previewed += controller.previewed_last_tick() && out.result == ControlResult::kOk;
    plant.step(out.u, 0.01);
  }
  CHECK(quadtrack::test::allocation_count() - before == 0);
  CHECK(previewed == 3090);
}

TEST_CASE(
    "square-best.yaml: centimetre error on the nominal - the lagging and the mismatched plant") {
  // The targets of the preset (whole-flight RMS d <= 2 cm, max d <= 6 cm, |u| <= 1,
  // no hover, no solver fault) on the plants it was tuned for.
  const std::vector<std::vector<std::string>> plants{
      {},
      {"plant.input_lag_s=0.15", "plant.actuation_delay_s=0.05"},
      {"plant.model.velocity_gain=1.1664", "plant.model.velocity_damping=-0.61104"},
      {"plant.model.velocity_gain=1.7496", "plant.model.velocity_damping=-0.40736"}};
  for (const auto& plant : plants) {
    auto sim = simulator("square-best.yaml", plant);
    const auto r = fly(sim, 35.0);
    INFO((plant.empty() ? std::string("nominal") : plant.front())
         << ": RMS d " << r.summary.rms_d_m << " m, max d " << r.summary.max_d_m << " m");
    CHECK(r.summary.rms_d_m <= 0.02);
    CHECK(r.summary.max_d_m <= 0.06);
    CHECK(r.summary.max_abs_u <= 1.0);
    CHECK(r.summary.hover_ticks == 0);
    CHECK(r.summary.solver_faults == 0);
  }
}
