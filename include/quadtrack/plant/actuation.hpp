// Between a command and the airframe: a pure delay (the link and the drone's
// control loop) and a first-order lag on the inputs. The hover flag travels
// with the command, so a flag-0 PCMD takes effect as late as any other.
#pragma once

#include <cstddef>
#include <vector>

#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::plant {

struct Actuated {
  model::Control u = model::Control::Zero();
  bool hover = false;  // PCMD flag 0
};

class Actuation {
 public:
  // The delay is a whole number of steps of 1 / rate_hz (rounded).
  Actuation(double delay_s, double lag_s, double rate_hz);

  void reset();
  // One integration step of h seconds with `commanded` sent now; returns what acts.
  const Actuated& advance(const Actuated& commanded, double h);
  const Actuated& acting() const { return acting_; }

 private:
  double lag_s_;
  std::vector<Actuated> line_;  // ring buffer, sized at construction
  std::size_t head_ = 0;
  Actuated acting_;
};

}  // namespace quadtrack::plant
