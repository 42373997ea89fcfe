// Right after the take-off, before the position controller flies on mocap:
// does mocap see the drone move the way the drone's own sensors do?
//
//   climbing: the take-off's climb in mocap z vs navdata's altitude change;
//   settle, forward leg (PCMD pitch forward), brake (hover), sideways leg
//   (PCMD roll left), brake: the legs are open-loop body-frame commands, so a
//   wrong mocap frame cannot turn them into a fly-away; each leg moves a few
//   centimetres.
//
// Each leg compares navdata's body-frame displacement (its velocities
// integrated) with mocap's, rotated into the body frame by the mocap yaw at
// the leg's start. Both legs agree within angle_max and scale_max: passed.
// Otherwise the 2x2 map from mocap's body axes to the drone's names the
// mistake: a rotation (the rigid body's forward axis off the nose) or a
// reflection (an axis mirrored, x and y swapped). Pure: time comes in.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>

#include "quadtrack/daemon/frame_check_settings.hpp"
#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::daemon {

enum class ProbeState : std::uint8_t {
  kIdle,      // no take-off of ours under way
  kClimbing,  // take-off requested, the drone not yet flying
  kSettle,
  kForward,
  kBrakeForward,
  kSide,
  kBrakeSide,
  kPassed,
  kFailed,
};
const char* to_string(ProbeState state);

enum class ProbeFinding : std::uint8_t {
  kNone,
  kClimb,     // mocap z did not follow the climb
  kNoMotion,  // navdata saw the drone move less than min_move (inconclusive: land)
  kScale,     // mocap saw a different distance (another object, a wrong unit)
  kRotated,   // mocap's body axes are rotated from the drone's (yaw offset)
  kMirrored,  // mocap's body axes are a reflection of the drone's
  kNoData,    // mocap or navdata went missing during the probe
};
const char* to_string(ProbeFinding finding);

struct ProbeInput {
  double t_s = 0;
  bool airborne = false;  // the drone reports flying
  bool has_pose = false;  // a fresh accepted mocap pose
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw_rad = 0;
  bool new_navdata = false;  // a navdata packet not seen before
  double navdata_t_s = 0;    // its receive time
  double vx_m_s = 0, vy_m_s = 0;  // body frame, x forward, y left
  double altitude_m = 0;
};

struct ProbeOutput {
  ProbeState state = ProbeState::kIdle;
  bool command = false;  // fly `u` this tick (PCMD progressive); false: hover
  model::Control u = model::Control::Zero();
  bool finished = false;  // passed or failed, this tick
};

class FrameProbe {
 public:
  explicit FrameProbe(const FrameCheckSettings& settings = {}) : settings_(settings) {}

  // The take-off was requested at in.t_s (the drone is still on the floor).
  void begin(const ProbeInput& in);
  // Stops (landed, another state): back to idle, keeping the last verdict.
  void cancel();
  void update(const ProbeInput& in, ProbeOutput& out);

  ProbeState state() const { return state_; }
  bool running() const;
  ProbeFinding finding() const { return finding_; }
  // The mocap-to-drone body map from the two legs (identity for a right frame).
  const Eigen::Matrix2d& map() const { return map_; }
  // The last verdict as a line (what was found, how to fix it); "" before one.
  const char* message() const { return message_.data(); }

 private:
  struct Leg {
    Eigen::Vector2d navdata = Eigen::Vector2d::Zero();  // body frame, m
    Eigen::Vector2d mocap = Eigen::Vector2d::Zero();    // body frame (mocap yaw), m
  };
  void enter(ProbeState next, const ProbeInput& in);
  void start_leg(const ProbeInput& in);
  void end_leg(const ProbeInput& in, Leg& leg);
  void fail(ProbeFinding finding, const ProbeInput& in);
  void judge(const ProbeInput& in);

  FrameCheckSettings settings_;
  ProbeState state_ = ProbeState::kIdle;
  ProbeFinding finding_ = ProbeFinding::kNone;
  double since_s_ = 0;  // when the state began
  double last_pose_s_ = 0;
  bool has_last_navdata_ = false;
  double last_navdata_s_ = 0;
  double z0_m_ = 0, altitude0_m_ = 0;
  bool has_z0_ = false;
  Eigen::Vector3d leg_start_ = Eigen::Vector3d::Zero();
  double leg_yaw_ = 0;
  Eigen::Vector2d integrated_ = Eigen::Vector2d::Zero();
  Leg forward_, side_;
  Eigen::Matrix2d map_ = Eigen::Matrix2d::Identity();
  std::array<char, 320> message_{};
};

}  // namespace quadtrack::daemon
