// The keys of the mocap frame checks (supervisor.frame_check.*): the one place
// their defaults, ranges and units are written (config/schema.hpp). Times are
// ms and angles degrees here, s and rad in the settings.
#pragma once

#include "quadtrack/config/schema.hpp"

namespace quadtrack::daemon {

inline constexpr config::Key kFrameCheckKeys[] = {
    config::flag("ground", true,
                 "refuse take-off while mocap disagrees with the drone on the floor"),
    config::number("floor_max_m", 0.2, 0.01, 10, "m", "|mocap z| on the floor at most this"),
    config::number("tilt_max_deg", 5, 0.5, 45, "deg", "mocap roll / pitch vs navdata's"),
    config::number("up_axis_tilt_deg", 60, 10, 90, "deg", "a tilt beyond this: an up-axis mix-up"),
    config::number("still_speed_m_s", 0.1, 0.01, 5, "m/s",
                   "moving above this while the other source is still (below half of it)"),
    config::flag("probe", true,
                 "after our take-off: climb check, then a forward and sideways probe"),
    config::number("climb_tolerance_m", 0.2, 0.01, 5, "m",
                   "mocap climb vs navdata's altitude change during the take-off"),
    config::number("probe_command", 0.15, 0.02, 0.5, "",
                   "normalised PCMD pitch / roll of each leg"),
    config::number("settle_ms", 300, 0, 5000, "ms", "hover before the first leg"),
    config::number("leg_ms", 800, 100, 3000, "ms", "each leg's command"),
    config::number("brake_ms", 800, 100, 5000, "ms", "hover after each leg"),
    config::number("min_move_m", 0.02, 0.001, 1, "m",
                   "navdata's displacement of a leg at least this, else inconclusive"),
    config::number("angle_max_deg", 30, 5, 80, "deg", "mocap vs navdata direction of each leg"),
    config::number("scale_max", 2.0, 1.1, 10, "",
                   "mocap / navdata displacement of a leg within [1/x, x]"),
    config::flag("monitor", true,
                 "in flight: navdata body velocity and tilt vs the mocap's velocity and tilt"),
    config::number("window_ms", 300, 50, 5000, "ms", "the innovation is averaged over this"),
    config::number("velocity_max_m_s", 0.15, 0.02, 5, "m/s", "mean innovation above this..."),
    config::number("sustain_ms", 300, 0, 10000, "ms", "...this long: failsafe frame_mismatch"),
    config::number("monitor_tilt_max_deg", 5, 1, 45, "deg",
                   "in flight: mean navdata vs mocap tilt above this, as long: frame_mismatch"),
};
inline constexpr config::Schema kFrameCheckSchema{"mocap frame checks", kFrameCheckKeys};

}  // namespace quadtrack::daemon
