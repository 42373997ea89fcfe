// Where the flight's config schemas are read, as both programs that fly read
// them (quadtrackd, quadtrack-sim run): the model, the controller and its
// parts, the missions. (The geofence is quadtrackd's: the simulator reads
// only three of its four keys, for the missions that keep inside it.)
#pragma once

#include <vector>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/control/controller_schema.hpp"
#include "quadtrack/control/follow/follow_schema.hpp"
#include "quadtrack/control/mission_schema.hpp"
#include "quadtrack/control/nmpc/nmpc_schema.hpp"
#include "quadtrack/control/tpc_schema.hpp"
#include "quadtrack/estimation/estimator_schema.hpp"
#include "quadtrack/model/model_schema.hpp"

namespace quadtrack::control {

inline std::vector<config::Mount> control_mounts() {
  return {
      {"model", &model::kModelSchema},
      {"control", &kControllerSchema},
      {"control.estimator", &estimation::kEstimatorSchema},
      {"control.estimator.jump_gate", &estimation::kJumpGateSchema},
      {"control.nmpc", &kNmpcSchema},
      {"control.tpc", &kTpcSchema},
      {"mission", &kMissionSchema},
      {"mission.follow", &kFollowSchema},
      {"mission.identify", &kIdentifySchema},
  };
}

}  // namespace quadtrack::control
