// The motion-capture setup mistakes a lab makes before a first flight, as the
// simulator's VRPN server publishes them (`sim.vrpn.frame_error`): each maps
// the vehicle's true world pose to the world pose a client configured for the
// correct frame reads back. Pure; the pose source of `quadtrack-sim serve`
// applies it, and the flight-loop tests apply it to their poses.
//
//   yaw_90, yaw_180  the rigid body's forward axis 90 / 180 deg off the nose
//                    (orientation q * Rz(a); the position is right)
//   swap_xy          mocap x and y exchanged (position and orientation: S p, S R S)
//   mirror_x         mocap x mirrored (S = diag(-1, 1, 1))
//   y_up             a Y-up stream read as Z-up: p -> Rx(-90) p, R -> Rx(-90) R Rx(90)
//   tilt_10          the rigid body defined while the drone sat tilted 10 deg (roll)
//   swap_body        from frame_error_at_s (after the first take-off) the tracker
//                    follows another object: the pose jumps by frame_error_offset_m
//                    and stays where that object rests (it does not move with the drone)
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string_view>

#include "quadtrack/mocap/frames.hpp"

namespace quadtrack::sim {

enum class FrameError : std::uint8_t {
  kNone,
  kYaw90,
  kYaw180,
  kSwapXy,
  kMirrorX,
  kYUp,
  kTilt10,
  kSwapBody
};
inline constexpr std::size_t kFrameErrorCount = 8;

const char* to_string(FrameError error);
std::optional<FrameError> frame_error_from_string(std::string_view text);

struct FrameErrorSettings {
  FrameError error = FrameError::kNone;
  double at_s = 0.0;  // swap_body: s after the first take-off
  Eigen::Vector3d offset_m{0.05, 0.05, 0.0};  // swap_body: where the other object rests
};

class FrameErrorModel {
 public:
  explicit FrameErrorModel(const FrameErrorSettings& settings = {}) : settings_(settings) {}

  // The pose the faulty setup reports for the true pose `truth`;
  // since_takeoff_s < 0: not yet taken off (swap_body waits for it).
  mocap::WorldPose apply(const mocap::WorldPose& truth, double since_takeoff_s);

  bool swapped() const { return swapped_; }
  const FrameErrorSettings& settings() const { return settings_; }

 private:
  FrameErrorSettings settings_;
  bool swapped_ = false;
  mocap::WorldPose other_;  // swap_body: the other object's pose
};

}  // namespace quadtrack::sim
