// Before take-off, with the drone on the floor: does the mocap pose agree with
// the drone's own sensors? A tilted rigid body, a Y-up stream read as Z-up, an
// origin off the floor, or a tracker name that belongs to something moving
// all show here, before any motor turns. Pure.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>

#include "quadtrack/daemon/frame_check_settings.hpp"

namespace quadtrack::daemon {

// Roll and pitch of an orientation (body in W, x forward, y left, z up):
// the ZYX Euler angles, rad.
struct Tilt {
  double roll = 0;
  double pitch = 0;
};
Tilt tilt_of(const Eigen::Quaterniond& orientation);
// Navdata's theta (pitch, nose up positive) and phi (roll, right side down
// positive) as roll and pitch in W's body convention (pitch nose down positive).
Tilt navdata_tilt(double theta_rad, double phi_rad);

struct GroundCheckInput {
  bool has_pose = false;  // a fresh mocap pose
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  bool has_velocity = false;  // the mocap's velocity is known (mocap_velocity.hpp)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  bool has_navdata = false;  // fresh navdata with its demo block
  double theta_rad = 0, phi_rad = 0;
  double vx_m_s = 0, vy_m_s = 0;  // navdata's body velocities (vehicle frame, x forward, y left)
};

enum class GroundFinding : std::uint8_t {
  kOk,
  kUnknown,        // no fresh pose, velocity or navdata to judge by: nothing said
  kUpAxis,         // mocap tilt near 90 deg: Y-up read as Z-up (or the reverse)
  kTilted,         // mocap roll / pitch off navdata's
  kNotOnFloor,     // mocap z not near 0
  kMocapMoving,    // mocap moves, navdata still
  kNavdataMoving,  // navdata moves, mocap still
};
const char* to_string(GroundFinding finding);

struct GroundVerdict {
  GroundFinding finding = GroundFinding::kUnknown;
  Tilt mocap, navdata;
  double z_m = 0;
  double mocap_speed_m_s = 0, navdata_speed_m_s = 0;
};

GroundVerdict check_ground(const FrameCheckSettings& settings, const GroundCheckInput& in);

// One line: what is wrong and how to fix it in the mocap software; NUL-terminated,
// returns the length. Allocates nothing.
std::size_t describe(const GroundVerdict& verdict, const FrameCheckSettings& settings, char* buffer,
                     std::size_t size) noexcept;

}  // namespace quadtrack::daemon
