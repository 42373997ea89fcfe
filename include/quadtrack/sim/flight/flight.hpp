// The in-process closed loop: the Controller against the simulated plant
// (`plant.type`: paper or attitude), stepped at the control rate as fast as the
// machine runs. Each tick the plant's mocap pose and its navdata velocity go
// in, the command comes out and the plant flies it: a PCMD when the tick is
// kOk, else the drone's own hover (flag 0), as the daemon sends. A follow
// mission also gets a simulated target's pose each tick (`sim.target`).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "quadtrack/control/controller.hpp"
#include "quadtrack/control/mission.hpp"
#include "quadtrack/plant/vehicle_plant.hpp"
#include "quadtrack/sim/flight/flight_schema.hpp"
#include "quadtrack/sim/flight/flight_summary.hpp"
#include "quadtrack/sim/flight/target_path.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::sim {

struct FlightSettings {
  model::State initial_state = model::State::Zero();  // the paper's eq. (7)
  bool navdata_velocity = kFlightSchema.flag("navdata_velocity");  // feed the plant's velocity as navdata each tick
  double duration_s = 30.0;      // `mission.duration_s` (set by FlightSimulator::from_config)

  // Reads `<prefix>.initial_state` and `<prefix>.navdata_velocity`.
  static FlightSettings from_config(const config::Config& config,
                                    const std::string& prefix = "sim.flight");
};

struct FlightResult {
  FlightSummary summary;
  std::vector<control::ControllerOutput> rows;  // one per tick, t = 0 .. duration
};

class FlightSimulator {
 public:
  FlightSimulator(const FlightSettings& flight, const control::ControllerSettings& controller,
                  const plant::PlantSettings& plant, std::unique_ptr<control::Reference> mission,
                  const plant::PlantLimits& limits = {});

  // Everything from one config: `sim.flight`, `control`, `model`, `plant`, `mission`,
  // `sim.target` (required, enabled, for mission.type follow) and the limits the
  // daemon's session would send the drone (`drone.limits.*`).
  // Throws config::ConfigError naming the first bad key.
  static FlightSimulator from_config(const config::Config& config);

  // Flies from t = 0 to duration_s (inclusive) at the control rate.
  FlightResult run(double duration_s);
  FlightResult run() { return run(settings_.duration_s); }
  const FlightSettings& settings() const { return settings_; }

  // The target a follow mission follows (its pose goes in every tick) and the
  // mission's settings (the offset and the fence the summary measures against).
  void set_target(const TargetPathSettings& target, const control::FollowSettings& follow);

  control::Controller& controller() { return controller_; }
  plant::VehiclePlant& plant() { return *plant_; }
  const TargetPath* target() const { return target_.get(); }

 private:
  FlightSettings settings_;
  control::Controller controller_;
  std::unique_ptr<plant::VehiclePlant> plant_;
  std::unique_ptr<TargetPath> target_;
  control::FollowSettings follow_;
};

// The point a follow mission aims at: the target's pose plus the offset (in
// the world frame, or turned by the target's yaw).
Eigen::Vector3d offset_target(const control::Target& target, const control::FollowSettings& follow);

}  // namespace quadtrack::sim
