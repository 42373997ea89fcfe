#include "quadtrack/daemon/frame_ground_check.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace quadtrack::daemon {

namespace {
constexpr double kDeg = 180.0 / std::numbers::pi;

std::size_t finish(int n, char* buffer, std::size_t size) {
  if (n < 0) {
    buffer[0] = '\0';
    return 0;
  }
  return static_cast<std::size_t>(n) < size ? static_cast<std::size_t>(n) : size - 1;
}
}  // namespace

Tilt tilt_of(const Eigen::Quaterniond& orientation) {
  const Eigen::Matrix3d r = orientation.normalized().toRotationMatrix();
  Tilt t;
  t.pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  t.roll = std::atan2(r(2, 1), r(2, 2));
  return t;
}

Tilt navdata_tilt(double theta_rad, double phi_rad) { return Tilt{phi_rad, -theta_rad}; }

const char* to_string(GroundFinding finding) {
  switch (finding) {
    case GroundFinding::kOk:
      return "ok";
    case GroundFinding::kUnknown:
      return "unknown";
    case GroundFinding::kUpAxis:
      return "up_axis";
    case GroundFinding::kTilted:
      return "tilted";
    case GroundFinding::kNotOnFloor:
      return "not_on_floor";
    case GroundFinding::kMocapMoving:
      return "mocap_moving";
    case GroundFinding::kNavdataMoving:
      return "navdata_moving";
  }
  return "?";
}

GroundVerdict check_ground(const FrameCheckSettings& s, const GroundCheckInput& in) {
  GroundVerdict v;
  if (!in.has_pose || !in.has_navdata) return v;  // kUnknown: the health checks refuse this
  v.mocap = tilt_of(in.orientation);
  v.navdata = navdata_tilt(in.theta_rad, in.phi_rad);
  v.z_m = in.position.z();
  v.navdata_speed_m_s = std::hypot(in.vx_m_s, in.vy_m_s);
  // The angle between the body's z axis and W's: large only for a frame mix-up.
  const Eigen::Vector3d up = in.orientation.normalized() * Eigen::Vector3d::UnitZ();
  const double mocap_tilt = std::acos(std::clamp(up.z(), -1.0, 1.0));
  const double roll_error = std::abs(std::remainder(v.mocap.roll - v.navdata.roll, 2 * std::numbers::pi));
  const double pitch_error = std::abs(v.mocap.pitch - v.navdata.pitch);
  // NaN anywhere fails every comparison below as a mismatch, never as a pass.
  if (!(mocap_tilt <= s.up_axis_tilt_rad)) {
    v.finding = GroundFinding::kUpAxis;
  } else if (!(roll_error <= s.tilt_max_rad && pitch_error <= s.tilt_max_rad)) {
    v.finding = GroundFinding::kTilted;
  } else if (!(std::abs(v.z_m) <= s.floor_max_m)) {
    v.finding = GroundFinding::kNotOnFloor;
  } else if (!in.has_velocity) {
    v.finding = GroundFinding::kUnknown;
  } else {
    v.mocap_speed_m_s = in.velocity.head<2>().norm();
    const double still = 0.5 * s.still_speed_m_s;
    if (!(v.mocap_speed_m_s <= s.still_speed_m_s) && v.navdata_speed_m_s <= still) {
      v.finding = GroundFinding::kMocapMoving;
    } else if (!(v.navdata_speed_m_s <= s.still_speed_m_s) && v.mocap_speed_m_s <= still) {
      v.finding = GroundFinding::kNavdataMoving;
    } else {
      v.finding = GroundFinding::kOk;
    }
  }
  return v;
}

std::size_t describe(const GroundVerdict& v, const FrameCheckSettings& s, char* buffer,
                     std::size_t size) noexcept {
  if (buffer == nullptr || size == 0) return 0;
  int n = 0;
  switch (v.finding) {
    case GroundFinding::kOk:
      n = std::snprintf(buffer, size, "mocap frame agrees with the drone on the floor");
      break;
    case GroundFinding::kUnknown:
      n = std::snprintf(buffer, size, "frame check: no fresh mocap pose, mocap velocity or navdata yet");
      break;
    case GroundFinding::kUpAxis:
      n = std::snprintf(
          buffer, size,
          "mocap says the drone lies on its side (roll %.0f, pitch %.0f deg; navdata roll %.1f, "
          "pitch %.1f deg): a Y-up stream read as Z-up or the reverse; set Motive's streaming Up "
          "Axis to Z (or mocap.frame.up_axis: y to match it)",
          v.mocap.roll * kDeg, v.mocap.pitch * kDeg, v.navdata.roll * kDeg, v.navdata.pitch * kDeg);
      break;
    case GroundFinding::kTilted:
      n = std::snprintf(
          buffer, size,
          "mocap tilt roll %.1f, pitch %.1f deg but navdata says roll %.1f, pitch %.1f deg (limit "
          "%.1f deg): the rigid body was defined while the drone sat tilted (set the drone level "
          "on the floor, nose along +x, and redefine it: Motive's Reset To Current Orientation, "
          "Tracker's object orientation reset); if the tilt follows the drone's heading, the "
          "stream's up axis is not mocap.frame.up_axis (Motive's streaming Up Axis)",
          v.mocap.roll * kDeg, v.mocap.pitch * kDeg, v.navdata.roll * kDeg, v.navdata.pitch * kDeg,
          s.tilt_max_rad * kDeg);
      break;
    case GroundFinding::kNotOnFloor:
      n = std::snprintf(buffer, size,
                        "mocap z = %.2f m with the drone on the floor (limit %.2f m): the mocap "
                        "origin is not on the floor (set the ground plane: Motive's Calibration > "
                        "Ground Plane, or mocap.frame.offset_m), or the stream's up axis is not "
                        "mocap.frame.up_axis (a Y-up stream read as Z-up puts a horizontal axis in z)",
                        v.z_m, s.floor_max_m);
      break;
    case GroundFinding::kMocapMoving:
      n = std::snprintf(buffer, size,
                        "mocap sees the tracker moving at %.2f m/s while navdata says the drone "
                        "is still (limit %.2f m/s): the tracker name is another object's; check "
                        "mocap.tracker and which rigid body carries that name",
                        v.mocap_speed_m_s, s.still_speed_m_s);
      break;
    case GroundFinding::kNavdataMoving:
      n = std::snprintf(buffer, size,
                        "navdata says the drone moves at %.2f m/s while mocap sees the tracker "
                        "still (limit %.2f m/s): the tracker is not on this drone; check "
                        "mocap.tracker and the rigid body's markers",
                        v.navdata_speed_m_s, s.still_speed_m_s);
      break;
  }
  return finish(n, buffer, size);
}

}  // namespace quadtrack::daemon
