// Beyond the paper: mission preview (control.nmpc.preview). Where the mission
// is known in advance, the NMPC's target at tau along the horizon is the
// mission's own reference at mission time t + tau (position, and the velocity
// and input feed-forward of its derivative) instead of the target of time t
// held still or extrapolated: the NMPC sees a corner coming. The TPC's shift of
// this tick is added to every point (it corrects what the model does not know).
#pragma once

#include "quadtrack/control/feedforward.hpp"
#include "quadtrack/control/nmpc/stage_targets.hpp"
#include "quadtrack/control/reference/reference.hpp"

namespace quadtrack::control {

struct PreviewInput {
  double mission_t = 0;           // s, mission time of this tick
  double horizon_s = 0;           // the NMPC's horizon T(t) at this tick
  Target shift = Target::Zero();  // the TPC's x_des - w of this tick
  Target x_des = Target::Zero();  // the TPC's target of this tick (its yaw branch)
  double psi_rad = 0;             // the vehicle's yaw (frame of the velocity targets)
  Feedforward feedforward;        // which feed-forwards each point carries
  model::ModelParameters model;   // the prediction model (input feed-forward)
};

class MissionPreview {
 public:
  // A buffer of steps + 1 points: the N stages and the horizon's end.
  explicit MissionPreview(int steps);

  // Point j = 0..steps at tau_j = j T(t) / N: [w(t + tau_j) + shift, feed-forward].
  // Allocates nothing (Reference::sample does not).
  const StageTargets& sample(const Reference& mission, const PreviewInput& input);
  const StageTargets& targets() const { return targets_; }
  int steps() const { return steps_; }

 private:
  int steps_;
  StageTargets targets_;
};

}  // namespace quadtrack::control
