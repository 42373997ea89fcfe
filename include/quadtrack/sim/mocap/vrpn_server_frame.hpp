// World frame -> the mocap frame the simulated VRPN server publishes in: the
// exact inverse of mocap::FrameConverter, so that a client configured with the
// same FrameSettings reads back the world pose the simulator flew.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>

#include "quadtrack/mocap/frames.hpp"
#include "quadtrack/mocap/vrpn_tracker.hpp"

namespace quadtrack::sim {

// A level body (no roll, no pitch: the model of eq. (3)) at `position`,
// heading `yaw`: the pose source of a simulated vehicle.
mocap::WorldPose level_pose(const Eigen::Vector3d& position, double yaw);
// The vehicle as a mocap sees it: heading `yaw`, leaning forward (nose down)
// by `tilt_forward_rad` and to its left by `tilt_left_rad` (the drone's tilt,
// as plant::NavdataReading gives it): R = Rz(yaw) Ry(forward) Rx(-left).
mocap::WorldPose vehicle_pose(const Eigen::Vector3d& position, double yaw, double tilt_forward_rad,
                              double tilt_left_rad);

class WorldToMocap {
 public:
  explicit WorldToMocap(const mocap::FrameSettings& settings = {});

  // p_m = R^-1 (p_W - offset), q_m = R^-1 * q_W * q_up, with R = q_fixed * q_up.
  mocap::vrpn::PosQuat convert(const mocap::WorldPose& pose, std::int32_t sensor) const;

 private:
  Eigen::Quaterniond inverse_rotation_;  // R^-1
  Eigen::Quaterniond up_;                // q_up
  Eigen::Vector3d offset_;
};

}  // namespace quadtrack::sim
