// The keys the controller reads itself (control.*: its rate, the NMPC's
// feed-forwards and convergence watch under control.nmpc, the model check
// control.mismatch.*): the one place their defaults, ranges and units are
// written (config/schema.hpp). Its parts have their own: the estimator
// (estimation/estimator_schema.hpp), the TPC, the NMPC solver.
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::control {

inline constexpr config::Key kControllerKeys[] = {
    config::number("rate_hz", 100, 1, 1000, "Hz", "control loop rate; also the first tick's dt"),
    config::flag("nmpc.feedforward_velocity", false,
                 "beyond the paper: velocity targets are dw/dt in the vehicle frame"),
    config::flag("nmpc.feedforward_input", false,
                 "beyond the paper: u_ref is the model's steady input for dw/dt"),
    config::flag("nmpc.feedforward_target_motion", false,
                 "beyond the paper: the target moves along the horizon at dw/dt"),
    config::flag("nmpc.preview", false,
                 "beyond the paper: the target at tau is the mission's reference at t + tau"),
    config::flag("nmpc.convergence.enabled", true, "not converged -> hover"),
    config::number("nmpc.convergence.residual_limit", 0.5, 1e-9, 1e6, "",
                   "||F|| above this for hold_s is a fault"),
    config::number("nmpc.convergence.hold_s", 0.1, 0, 10, "s", "this long above the limit"),
    config::within(config::number("nmpc.convergence.clear_limit", 0.25, 0, 1e6, "",
                                  "the fault clears only at or below this ..."),
                   "[0, residual_limit]"),
    config::number("nmpc.convergence.clear_s", 0.5, 0, 60, "s", "... for this long"),
    config::flag("mismatch.enabled", true, "in flight: does the drone respond as model.* says?"),
    config::number("mismatch.ratio_limit", 1.5, 1.05, 100, "",
                   "warn when the measured gain is off the model's by this factor"),
    config::number("mismatch.hold_s", 3.0, 0.5, 600, "s", "... for this long"),
    config::number("mismatch.repeat_s", 60.0, 1, 86400, "s", "at most one warning per this long"),
};
inline constexpr config::Schema kControllerSchema{"controller", kControllerKeys};

}  // namespace quadtrack::control
