// Every config schema quadtrack-sim reads (run and serve), where it reads it;
// printed by `quadtrack-sim --print-schema` (config/schema_json.hpp). Not
// mounted: drone.limits and geofence (run reads three keys of each; quadtrackd's
// schema has them), and the lists read by hand
// (sim.vrpn.trackers, mission.waypoints.points). drone.host, drone.at_port and
// drone.navdata_port are the fake drone's own here (it binds 127.0.0.1; port 0
// is ephemeral): config/default.yaml documents quadtrackd's.
#pragma once

#include <vector>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/control/control_mounts.hpp"
#include "quadtrack/mocap/mocap_schema.hpp"
#include "quadtrack/model/model_schema.hpp"
#include "quadtrack/plant/plant_schema.hpp"
#include "quadtrack/sim/drone/fake_drone_schema.hpp"
#include "quadtrack/sim/faults/sim_faults_schema.hpp"
#include "quadtrack/sim/flight/flight_schema.hpp"
#include "quadtrack/sim/flight/target_path_schema.hpp"
#include "quadtrack/sim/mocap/vrpn_server_schema.hpp"

namespace quadtrack::sim_tool {

inline std::vector<config::Mount> sim_schema() {
  std::vector<config::Mount> mounts = control::control_mounts();
  // clang-format off
  const std::vector<config::Mount> own = {
      {"plant", &plant::kPlantSchema},
      {"plant.model", &model::kModelSchema},
      {"sim.flight", &sim::kFlightSchema},
      {"drone", &sim::kFakeDroneEndpointSchema},
      {"sim.drone", &sim::kFakeDroneSchema},
      {"sim.vrpn", &sim::kVrpnServerSchema},
      {"sim.vrpn.frame", &mocap::kFrameSchema},
      {"sim.faults", &sim::kSimFaultSchema},
      {"sim.faults.at", &sim::kLinkFaultSchema},
      {"sim.faults.navdata", &sim::kLinkFaultSchema},
      {"sim.faults.mocap", &sim::kLinkFaultSchema},
      {"sim.faults.mocap_blackout", &sim::kFaultWindowSchema},
      {"sim.faults.navdata_blackout", &sim::kFaultWindowSchema},
      {"sim.faults.spoof", &sim::kFaultWindowSchema},
      {"sim.target", &sim::kTargetPathSchema},
      {"sim.target.blackout", &sim::kFaultWindowSchema},
      {"sim.target.jump", &sim::kFaultWindowSchema},
  };
  // clang-format on
  mounts.insert(mounts.end(), own.begin(), own.end());
  return mounts;
}

}  // namespace quadtrack::sim_tool
