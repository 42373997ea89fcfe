// A mission's reference w(t): the target pose [x, y, z, psi] in the world
// frame, its time derivative, and the index of the segment it is on (the TPC
// resets its integrator when the segment changes, e.g. at a square's corner).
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
};

}  // namespace quadtrack::control
