#include "quadtrack/sim/flight.hpp"

#include <cmath>

#include "quadtrack/config/config.hpp"

namespace quadtrack::sim {

FlightSettings FlightSettings::from_config(const config::Config& c, const std::string& prefix) {
  FlightSettings s;  // starts at the defaults
  const auto x0 = c.get_doubles(prefix + ".initial_state",
                                {s.initial_state.data(), s.initial_state.data() + 6}, -1000, 1000);
  for (int i = 0; i < 6; ++i) s.initial_state(i) = x0[static_cast<std::size_t>(i)];
  s.navdata_velocity = c.get_bool(prefix + ".navdata_velocity", s.navdata_velocity);
  return s;
}

FlightSimulator::FlightSimulator(const FlightSettings& flight,
                                 const control::ControllerSettings& controller,
                                 const plant::PlantSettings& plant,
                                 std::unique_ptr<control::Reference> mission)
    : settings_(flight),
      controller_(controller, std::move(mission)),
      plant_(plant, flight.initial_state) {}

FlightSimulator FlightSimulator::from_config(const config::Config& c) {
  auto flight = FlightSettings::from_config(c, "sim.flight");
  const auto controller = control::ControllerSettings::from_config(c, "control");
  const auto plant = plant::PlantSettings::from_config(c, "plant");
  const auto mission = control::MissionSettings::from_config(c, "mission");
  flight.duration_s = mission.duration_s;
  return FlightSimulator(flight, controller, plant, control::make_reference(mission, "mission"));
}

FlightResult FlightSimulator::run(double duration_s) {
  const double dt = 1.0 / controller_.settings().rate_hz;
  const auto ticks = static_cast<std::size_t>(std::floor(duration_s / dt + 1e-9)) + 1;
  FlightResult result;
  result.rows.reserve(ticks);
  control::ControllerInput in;
  in.flying = true;
  in.has_pose = true;
  in.has_velocity = settings_.navdata_velocity;
  for (std::size_t k = 0; k < ticks; ++k) {
    const double t = static_cast<double>(k) * dt;
    const plant::Pose pose = plant_.measure_pose();
    in.pose = {t, pose.x, pose.y, pose.z, pose.psi};
    in.velocity = {t, plant_.state()(model::kVx), plant_.state()(model::kVy)};
    in.t_s = t;
    controller_.update(in, result.rows.emplace_back());
    plant_.step(result.rows.back().u, dt);
  }
  result.summary = summarize(result.rows);
  return result;
}

}  // namespace quadtrack::sim
