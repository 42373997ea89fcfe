// Beyond the paper: the NMPC's velocity and input targets from the reference's
// motion (control.nmpc.feedforward_velocity, feedforward_input). One function
// serves the single target of a tick and each point of a mission preview.
#pragma once

#include "quadtrack/control/reference/reference.hpp"
#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::control {

struct Feedforward {
  bool velocity = false;  // x_des(vx_V, vy_V) = dw/dt in the vehicle frame (else left as is)
  bool input = false;     // u_ref = the model's steady input for dw/dt (else left as is)
};

// The world-frame reference rate w_dot seen from a vehicle at yaw psi_rad:
// writes x_des's velocity targets and/or u_ref as `ff` asks (each input
// clamped to its bound |u| <= 1). Allocates nothing.
void apply_feedforward(const Feedforward& ff, const Target& w_dot, double psi_rad,
                       const model::ModelParameters& model, model::State& x_des,
                       model::Control& u_ref);

}  // namespace quadtrack::control
