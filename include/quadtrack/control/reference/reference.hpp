// A mission's reference w(t): the target pose [x, y, z, psi] in the world
// frame, its time derivative, and the index of the segment it is on (the TPC
// resets its integrator when the segment changes, e.g. at a square's corner).
// A live reference (control/follow: another tracked body) also learns, once
// per tick before it is sampled, what the controller knows (advance()).
#pragma once

#include <Eigen/Core>

namespace quadtrack::control {

// [x, y, z, psi]; indices as model::kX .. model::kPsi.
using Target = Eigen::Vector4d;

struct ReferenceSample {
  Target w = Target::Zero();
  Target w_dot = Target::Zero();  // dw/dt (world frame)
  int segment = 0;
  bool finished = false;  // past the end: holding the final target
  bool abort = false;     // a live reference cannot go on (its target is lost): land
};

// One pose of a live target: [x, y, z, psi] in the world frame, measured at
// t_s on the controller's clock.
struct TargetObservation {
  double t_s = 0;
  Target pose = Target::Zero();
};

// What a live reference learns each tick, before it is sampled.
struct ReferenceTick {
  double t_s = 0;              // this tick, on the controller's clock
  bool active = false;         // the controller flies this reference now (flying, on the mission,
                               // estimate ok); false: idle, hold, hover or another mission
  bool vehicle_valid = false;  // the estimate below is usable
  Target vehicle = Target::Zero();                             // estimated [x, y, z, psi]
  Eigen::Vector3d vehicle_velocity = Eigen::Vector3d::Zero();  // world frame, m/s
  bool has_target = false;  // a new target pose since the last tick
  TargetObservation target;
};

class Reference {
 public:
  virtual ~Reference() = default;
  // w at mission time t (s); before 0 it is the start, after the end the final target.
  // Must not allocate: it is called every control tick.
  virtual ReferenceSample sample(double t) const = 0;
  virtual const char* name() const = 0;
  // True if sample(t) is fixed in advance for every t (a planned mission), so the
  // NMPC may look ahead along it (control.nmpc.preview); false for a target
  // that is only known as it comes (e.g. a live target).
  virtual bool known_in_advance() const { return false; }
  // Called once per control tick before sample(); planned missions ignore it.
  // Must not allocate.
  virtual void advance(const ReferenceTick& /*tick*/) {}
};

}  // namespace quadtrack::control
