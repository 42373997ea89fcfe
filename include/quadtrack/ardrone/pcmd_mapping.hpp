// The one place where the controller's u maps onto the drone's PCMD signs.
//
// Controller (docs/architecture.md, world/vehicle frames: x forward, y left, z up, yaw
// counter-clockwise about z), each in [-1, 1]:
//   u_f   > 0: move forward     u_s   > 0: move LEFT
//   u_z   > 0: climb            u_psi > 0: turn counter-clockwise
// Drone PCMD (docs/protocols/ardrone.md §3.2):
//   pitch < 0: nose down, move forward    roll > 0: bank right, move right
//   gaz   > 0: climb                      yaw  > 0: turn clockwise seen from above
// Hence pitch = -u_f, roll = -u_s, gaz = u_z, yaw = -u_psi.
#pragma once

#include "quadtrack/ardrone/at_command.hpp"
#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::ardrone {

// u -> PCMD with the progressive flag set, each value clamped to [-1, 1].
// A non-finite component gives Pcmd::hover() (flags 0): never send NaN bits.
// Hover (position hold) when there is no motion command is the caller's
// choice: send Pcmd::hover(), not zeros with the progressive flag.
Pcmd pcmd_from_control(const model::Control& u);

// The inverse, for the fake drone: PCMD values -> u, clamped to [-1, 1]
// (non-finite values read as 0). The flags are not looked at: a hover PCMD is
// the caller's case to handle.
model::Control control_from_pcmd(const Pcmd& pcmd);

}  // namespace quadtrack::ardrone
