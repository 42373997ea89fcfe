#include "quadtrack/sim/mocap/frame_error.hpp"

#include <Eigen/Geometry>
#include <array>
#include <numbers>

namespace quadtrack::sim {

namespace {

constexpr std::array<const char*, kFrameErrorCount> kNames{
    "none", "yaw_90", "yaw_180", "swap_xy", "mirror_x", "y_up", "tilt_10", "swap_body"};

// A relabelling S of the mocap axes (det -1 for these): p -> S p and the
// orientation's matrix R -> S R S (the rigid body's axes relabelled alike).
mocap::WorldPose relabel(const mocap::WorldPose& pose, const Eigen::Matrix3d& s) {
  mocap::WorldPose out;
  out.position = s * pose.position;
  const Eigen::Matrix3d r = s * pose.orientation.toRotationMatrix() * s;
  out.orientation = Eigen::Quaterniond(r).normalized();
  return out;
}

mocap::WorldPose finish(mocap::WorldPose pose) {
  if (pose.orientation.w() < 0) pose.orientation.coeffs() *= -1.0;
  pose.yaw = mocap::yaw_from_quaternion(pose.orientation);
  return pose;
}

}  // namespace

const char* to_string(FrameError error) {
  const auto i = static_cast<std::size_t>(error);
  return i < kNames.size() ? kNames[i] : "?";
}

std::optional<FrameError> frame_error_from_string(std::string_view text) {
  for (std::size_t i = 0; i < kNames.size(); ++i)
    if (text == kNames[i]) return static_cast<FrameError>(i);
  return std::nullopt;
}

mocap::WorldPose FrameErrorModel::apply(const mocap::WorldPose& truth, double since_takeoff_s) {
  using std::numbers::pi;
  mocap::WorldPose p = truth;
  switch (settings_.error) {
    case FrameError::kNone:
      return truth;
    case FrameError::kYaw90:
      p.orientation = truth.orientation * Eigen::AngleAxisd(pi / 2, Eigen::Vector3d::UnitZ());
      break;
    case FrameError::kYaw180:
      p.orientation = truth.orientation * Eigen::AngleAxisd(pi, Eigen::Vector3d::UnitZ());
      break;
    case FrameError::kSwapXy: {
      Eigen::Matrix3d s;
      s << 0, 1, 0, 1, 0, 0, 0, 0, 1;
      p = relabel(truth, s);
      break;
    }
    case FrameError::kMirrorX:
      p = relabel(truth, Eigen::Vector3d(-1, 1, 1).asDiagonal().toDenseMatrix());
      break;
    case FrameError::kYUp: {
      const Eigen::Quaterniond r(Eigen::AngleAxisd(-pi / 2, Eigen::Vector3d::UnitX()));
      p.position = r * truth.position;
      p.orientation = r * truth.orientation * r.conjugate();
      break;
    }
    case FrameError::kTilt10:
      p.orientation =
          truth.orientation * Eigen::AngleAxisd(10.0 * pi / 180.0, Eigen::Vector3d::UnitX());
      break;
    case FrameError::kSwapBody:
      if (!swapped_ && since_takeoff_s >= 0 && since_takeoff_s >= settings_.at_s) {
        swapped_ = true;
        other_ = truth;
        other_.position += settings_.offset_m;
      }
      if (!swapped_) return truth;
      p = other_;
      break;
  }
  p.orientation.normalize();
  return finish(p);
}

}  // namespace quadtrack::sim
