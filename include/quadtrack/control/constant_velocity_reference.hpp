// w(t) = start + velocity * t: a hover point (velocity 0) or the paper's
// ramp, eq. (9) (0.2 m/s along x at 1.5 m).
#pragma once

#include "quadtrack/control/reference/reference.hpp"

namespace quadtrack::control {

class ConstantVelocityReference final : public Reference {
 public:
  ConstantVelocityReference(const Target& start, const Target& velocity)
      : start_(start), velocity_(velocity) {}
  static ConstantVelocityReference hover(const Target& point) { return {point, Target::Zero()}; }

  ReferenceSample sample(double t) const override {
    ReferenceSample s;
    const double tc = t > 0 ? t : 0.0;
    s.w = start_ + velocity_ * tc;
    s.w_dot = t > 0 ? velocity_ : Target::Zero();
    return s;
  }
  const char* name() const override { return velocity_.isZero() ? "hover" : "ramp"; }
  bool known_in_advance() const override { return true; }

 private:
  Target start_;
  Target velocity_;
};

}  // namespace quadtrack::control
