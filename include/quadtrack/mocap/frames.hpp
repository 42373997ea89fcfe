// Mocap frame -> world frame W of docs/architecture.md (x forward, y left, z up, yaw
// counter-clockwise about z). Pure; the mocap client applies it once.
//
//   Z-up mocap (Vicon, Motive set to Z-up): axes taken as they are.
//   Y-up mocap (Motive's default): mocap (x, y, z) -> (x, -z, y), a +90 deg
//   rotation about x, so mocap x stays forward and mocap y becomes up. The
//   rigid body's own axes are assumed to follow the same convention, so the
//   orientation is conjugated: a body at identity in the mocap frame is
//   level and faces world x.
//   Then an optional fixed rotation (roll, pitch, yaw about x, y, z; applied
//   as Rz * Ry * Rx) and offset place the mocap origin in W:
//     p_W = R_fixed * R_up * p_mocap + offset
//     q_W = q_fixed * q_up * q_mocap * q_up^-1
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>

#include "quadtrack/mocap/vrpn_tracker.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::mocap {

enum class UpAxis : std::uint8_t { kZ, kY };

struct FrameSettings {
  UpAxis up_axis = UpAxis::kZ;
  Eigen::Vector3d rotation_rpy_rad = Eigen::Vector3d::Zero();  // fixed rotation mocap -> W
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();          // W position of the mocap origin

  // Keys: <prefix>.up_axis ("z" | "y"), <prefix>.rotation_rpy_deg
  // ([roll, pitch, yaw], each in [-360, 360]), <prefix>.offset_m ([x, y, z],
  // each in [-1000, 1000]). Throws config::ConfigError naming the key.
  static FrameSettings from_config(const config::Config& config, const std::string& prefix);
};

struct WorldPose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // m, in W
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body in W, normalised, w >= 0
  double yaw = 0;                                                   // rad, (-pi, pi]
};

class FrameConverter {
 public:
  explicit FrameConverter(const FrameSettings& settings = {});

  // No tracking volume is this large: a coordinate beyond it is a broken
  // (corrupted) report, not a position (m).
  static constexpr double kMaxAbsPositionM = 1e4;

  // Converts a tracker position and quaternion (x, y, z, w). Returns false
  // (and leaves `out` alone) if a number is not finite, a coordinate exceeds
  // kMaxAbsPositionM or the quaternion's norm is below 1e-6; otherwise the
  // quaternion is normalised first.
  bool to_world(const mocap::vrpn::Vector3& position, const mocap::vrpn::Quaternion& quat,
                WorldPose& out) const;
  bool to_world(const mocap::vrpn::PosQuat& report, WorldPose& out) const {
    return to_world(report.pos, report.quat, out);
  }
  // A free vector (velocity, acceleration) rotated into W, no offset.
  Eigen::Vector3d vector_to_world(const mocap::vrpn::Vector3& vector) const;

  // The whole rotation mocap -> W (R_fixed * R_up).
  const Eigen::Quaterniond& rotation() const { return rotation_; }

 private:
  Eigen::Quaterniond up_;        // q_up
  Eigen::Quaterniond rotation_;  // q_fixed * q_up
  Eigen::Vector3d offset_;
};

// Heading of an orientation about W's z axis, counter-clockwise, in (-pi, pi]:
// the direction the body's x axis points to when projected on the ground.
// q and -q give the same yaw; q need not be normalised.
double yaw_from_quaternion(const Eigen::Quaterniond& q);

}  // namespace quadtrack::mocap
