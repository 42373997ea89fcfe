// Whole-tick time of Controller::update (estimate -> reference -> TPC -> NMPC ->
// command) in the paper's square mission with TPC, closed around the simulated
// plant at 100 Hz, for N in {20, 50}. The first 0.5 s are warm-up.
#include <chrono>
#include <cstdio>
#include <vector>

#include "bench.hpp"
#include "quadtrack/control/controller.hpp"
#include "quadtrack/control/mission.hpp"
#include "quadtrack/plant/plant.hpp"

namespace quadtrack::bench {
namespace {

void run_controller(std::ostream& out) {
  char line[160];
  std::snprintf(line, sizeof line, "%-34s %4s %10s %10s %10s %12s\n", "scenario", "N", "median us",
                "p99 us", "max us", "solver p50");
  out << line;
  for (const int steps : {20, 50}) {
    control::MissionSettings mission;
    mission.type = control::MissionType::kSquare;
    control::ControllerSettings settings;
    settings.nmpc.steps = steps;
    settings.tpc.enabled = true;
    control::Controller controller(settings, control::make_reference(mission));
    model::State start = model::State::Zero();
    start(model::kZ) = mission.square_altitude_m;
    plant::Plant vehicle(plant::PlantSettings{}, start);

    const double dt = 1.0 / settings.rate_hz;
    const int ticks = static_cast<int>(mission.duration_s * settings.rate_hz);
    std::vector<double> step_us, solve_us;
    control::ControllerOutput o;
    step_us.reserve(static_cast<std::size_t>(ticks));
    solve_us.reserve(static_cast<std::size_t>(ticks));
    for (int k = 0; k <= ticks; ++k) {
      const double t = k * dt;
      const plant::Pose pose = vehicle.measure_pose();
      control::ControllerInput inputs;
      inputs.t_s = t;
      inputs.has_pose = true;
      inputs.pose = {t, pose.x, pose.y, pose.z, pose.psi};
      inputs.has_velocity = true;
      inputs.velocity = {t, vehicle.state()(model::kVx), vehicle.state()(model::kVy)};
      const auto begin = std::chrono::steady_clock::now();
      controller.update(inputs, o);
      const auto end = std::chrono::steady_clock::now();
      if (k >= 50) {
        step_us.push_back(std::chrono::duration<double, std::micro>(end - begin).count());
        solve_us.push_back(o.solve_us);
      }
      vehicle.step(o.u, dt);
    }
    const Percentiles p = percentiles(step_us);
    std::snprintf(line, sizeof line, "%-34s %4d %10.2f %10.2f %10.2f %12.2f\n",
                  "square a=1.5 v0=0.2, TPC on", steps, p.median, p.p99, p.max,
                  percentiles(solve_us).median);
    out << line;
  }
}

const Registration kRegistration{"controller", run_controller};

}  // namespace
}  // namespace quadtrack::bench
