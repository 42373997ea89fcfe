#include "quadtrack/sim/mocap/vrpn_server_frame.hpp"

namespace quadtrack::sim {

namespace {

// q_up of the codec's converter: its whole rotation when there is no fixed one.
Eigen::Quaterniond up_rotation(mocap::UpAxis axis) {
  mocap::FrameSettings up_only;
  up_only.up_axis = axis;
  return mocap::FrameConverter(up_only).rotation();
}

}  // namespace

mocap::WorldPose level_pose(const Eigen::Vector3d& position, double yaw) {
  mocap::WorldPose pose;
  pose.position = position;
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  pose.yaw = mocap::yaw_from_quaternion(pose.orientation);
  return pose;
}

mocap::WorldPose vehicle_pose(const Eigen::Vector3d& position, double yaw, double tilt_forward_rad,
                              double tilt_left_rad) {
  mocap::WorldPose pose;
  pose.position = position;
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                        Eigen::AngleAxisd(tilt_forward_rad, Eigen::Vector3d::UnitY()) *
                                        Eigen::AngleAxisd(-tilt_left_rad, Eigen::Vector3d::UnitX()));
  if (pose.orientation.w() < 0) pose.orientation.coeffs() *= -1.0;
  pose.yaw = mocap::yaw_from_quaternion(pose.orientation);
  return pose;
}

WorldToMocap::WorldToMocap(const mocap::FrameSettings& settings)
    : inverse_rotation_(mocap::FrameConverter(settings).rotation().conjugate()),
      up_(up_rotation(settings.up_axis)),
      offset_(settings.offset_m) {}

mocap::vrpn::PosQuat WorldToMocap::convert(const mocap::WorldPose& pose,
                                           std::int32_t sensor) const {
  const Eigen::Vector3d p = inverse_rotation_ * (pose.position - offset_);
  const Eigen::Quaterniond q =
      (inverse_rotation_ * pose.orientation.normalized() * up_).normalized();
  mocap::vrpn::PosQuat report;
  report.sensor = sensor;
  report.pos = {p.x(), p.y(), p.z()};
  report.quat = {q.x(), q.y(), q.z(), q.w()};
  return report;
}

}  // namespace quadtrack::sim
