#include "quadtrack/mocap/frames.hpp"

#include <cmath>
#include <numbers>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/mocap/mocap_schema.hpp"

namespace quadtrack::mocap {
namespace {

Eigen::Quaterniond from_rpy(const Eigen::Vector3d& rpy) {
  return Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX());
}

// Y-up -> Z-up: +90 deg about x maps (x, y, z) to (x, -z, y).
Eigen::Quaterniond up_rotation(UpAxis axis) {
  if (axis == UpAxis::kZ) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitX()));
}

Eigen::Vector3d to_eigen(const vrpn::Vector3& v) { return {v[0], v[1], v[2]}; }

}  // namespace

FrameSettings FrameSettings::from_config(const config::Config& config, const std::string& prefix) {
  const config::SchemaReader r(config, kFrameSchema, prefix);
  FrameSettings settings;
  settings.up_axis = r.choice("up_axis") == "y" ? UpAxis::kY : UpAxis::kZ;
  const auto rpy_deg = r.list<3>("rotation_rpy_deg");
  const auto offset = r.list<3>("offset_m");
  constexpr double kDegToRad = std::numbers::pi / 180;
  settings.rotation_rpy_rad = Eigen::Vector3d(rpy_deg[0], rpy_deg[1], rpy_deg[2]) * kDegToRad;
  settings.offset_m = Eigen::Vector3d(offset[0], offset[1], offset[2]);
  return settings;
}

FrameConverter::FrameConverter(const FrameSettings& settings)
    : up_(up_rotation(settings.up_axis)),
      rotation_((from_rpy(settings.rotation_rpy_rad) * up_).normalized()),
      offset_(settings.offset_m) {}

bool FrameConverter::to_world(const vrpn::Vector3& position, const vrpn::Quaternion& quat,
                              WorldPose& out) const {
  const Eigen::Vector3d p = to_eigen(position);
  // Eigen's constructor order is (w, x, y, z); VRPN sends (x, y, z, w).
  Eigen::Quaterniond q(quat[3], quat[0], quat[1], quat[2]);
  if (!p.allFinite() || !q.coeffs().allFinite()) return false;
  if (p.cwiseAbs().maxCoeff() > kMaxAbsPositionM) return false;
  const double norm = q.norm();
  if (!(norm >= 1e-6)) return false;
  q.coeffs() /= norm;
  WorldPose pose;
  pose.position = rotation_ * p + offset_;
  // The fixed rotation moves the frame; the up-axis change also re-labels the body's axes.
  pose.orientation = (rotation_ * q * up_.conjugate()).normalized();
  if (pose.orientation.w() < 0) pose.orientation.coeffs() = -pose.orientation.coeffs();
  pose.yaw = yaw_from_quaternion(pose.orientation);
  out = pose;
  return true;
}

Eigen::Vector3d FrameConverter::vector_to_world(const vrpn::Vector3& vector) const {
  return rotation_ * to_eigen(vector);
}

double yaw_from_quaternion(const Eigen::Quaterniond& q) {
  // Heading of the body x axis, R(q) * e_x, on the ground plane. Each term is
  // a product of two components, so q and -q agree, and the common scale of
  // an unnormalised q cancels in atan2.
  const double x = q.w() * q.w() + q.x() * q.x() - q.y() * q.y() - q.z() * q.z();
  const double y = 2 * (q.x() * q.y() + q.w() * q.z());
  double yaw = std::atan2(y, x);
  if (yaw <= -std::numbers::pi) yaw = std::numbers::pi;  // (-pi, pi]
  return yaw;
}

}  // namespace quadtrack::mocap
