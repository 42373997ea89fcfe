// The keys of the follow mission (mission.follow.*, with filter.*): the one
// place their defaults, ranges and units are written (config/schema.hpp). The
// geofence it keeps inside has its own (geofence_schema.hpp).
#pragma once

#include <numbers>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::control {

inline constexpr config::Key kFollowKeys[] = {
    config::text("tracker", "target", "the target's name in mocap.extra_trackers (not empty)"),
    config::numbers("offset_m", {0, 0, 1.5}, -100, 100, "m",
                    "where the drone stays relative to the target"),
    config::choice("offset_frame", "world", "world|target",
                   "the offset in the world frame, or turning with the target's yaw"),
    config::choice("yaw", "fixed", "fixed|face|target",
                   "yaw_rad, toward the target + yaw_rad, or the target's yaw + yaw_rad"),
    config::number("yaw_rad", 0, -std::numbers::pi, std::numbers::pi, "rad", "the yaw term"),
    config::number("max_speed_mps", 0.5, 0.01, 10, "m/s", "the reference never moves faster"),
    config::number("max_accel_mps2", 0.5, 0.01, 20, "m/s^2", "nor accelerates harder"),
    config::number("gain_per_s", 2.0, 0.01, 100, "1/s",
                   "how fast the reference closes a gap to the offset target"),
    config::number("max_yaw_rate_rad_s", 0.5, 0.01, 10, "rad/s", "the reference's yaw rate limit"),
    config::number("predict_s", 0.0, 0, 1, "s", "predict the target this far ahead"),
    config::number("stale_s", 0.2, 0.005, 10, "s", "no target pose this long: hold..."),
    config::number("lost_grace_s", 2.0, 0, 600, "s", "...and land if it stays stale this long"),
    config::number("fence_margin_m", 0.5, 0, 10, "m",
                   "the reference stays this far inside geofence.* (under half its extent)"),
    config::number("filter.position_noise_m", 0.003, 1e-6, 1, "m",
                   "mocap position noise of the target"),
    config::number("filter.yaw_noise_rad", 0.01, 1e-6, 1, "rad", "mocap yaw noise of the target"),
    config::number("filter.accel_noise", 0.3, 1e-6, 1000, "m/s^2/sqrt(Hz)",
                   "how quickly the target may change velocity"),
    config::number("filter.yaw_accel_noise", 2.0, 1e-6, 1000, "rad/s^2/sqrt(Hz)",
                   "the same for its yaw rate"),
    config::number("filter.reset_jump_m", 0.5, 0.01, 100, "m",
                   "a pose this far off the prediction restarts the filter"),
    config::number("filter.reset_gap_s", 0.5, 0.01, 60, "s",
                   "so does a pose after a gap this long"),
};
inline constexpr config::Schema kFollowSchema{"follow mission", kFollowKeys};

}  // namespace quadtrack::control
