// The keys of the CGMRES NMPC (control.nmpc, the solver's own; the controller
// reads convergence.* and the feed-forwards): the one place their defaults,
// ranges and units are written (config/schema.hpp).
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::control {

inline constexpr config::Key kNmpcKeys[] = {
    config::number("horizon_s", 1.0, 0.01, 30, "s",
                   "T_f of the horizon T(t) = T_f (1 - exp(-alpha t))"),
    config::number("horizon_alpha", 1.0, 0.01, 1000, "1/s", "growth rate alpha of T(t)"),
    config::integer("steps", 20, 1, 500, "", "N forward-Euler steps over the horizon"),
    config::integer("gmres_iterations", 5, 1, 100, "", "k_max GMRES iterations per update"),
    config::number("zeta", 100.0, 0.01, 1e6, "1/s", "continuation stabilisation gain"),
    config::numbers("q", {1, 1, 8, 3, 1.5, 1.5}, 0, 1e6, "",
                    "diag(Q) on [x, y, z, psi, vx_V, vy_V], eq. (8)"),
    config::numbers("r", {1.5, 1.5, 3.0, 3.1}, 1e-6, 1e6, "",
                    "diag(R) on [u_f, u_s, u_z, u_psi], eq. (8)"),
    config::numbers("qf", {0, 0, 0, 0, 0, 0}, 0, 1e6, "",
                    "diag of a terminal weight (the paper has none)"),
    config::number("dummy_weight", 0.01, 1e-6, 10, "", "r_d of the dummy-input penalty"),
    config::choice("jacobian", "analytic", "analytic|finite_difference",
                   "linearise once per update, or forward differences (Ohtsuka)"),
    config::number("fd_step", 1e-8, 1e-12, 1e-2, "", "h of the forward differences"),
    config::number("max_dt_s", 0.1, 1e-4, 10, "s", "longest continuation step"),
    config::number("init_tolerance", 1e-8, 1e-14, 1, "", "||F|| at which the cold start stops"),
    config::integer("init_max_iterations", 50, 1, 1000, "", "Newton iterations of the cold start"),
    config::integer("init_gmres_iterations", 40, 1, 1000, "",
                    "GMRES iterations per Newton step of the cold start"),
    config::number("divergence_threshold", 1000, 1e-9, 1e12, "",
                   "||F|| above this is a fault: no command, the caller hovers"),
};
inline constexpr config::Schema kNmpcSchema{"CGMRES NMPC, OCP (4)-(8)", kNmpcKeys};

}  // namespace quadtrack::control
