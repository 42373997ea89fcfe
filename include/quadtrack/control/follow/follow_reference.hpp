// The follow mission (mission.type follow): the reference w(t) is the pose of
// another tracked body (a tracker of mocap.extra_trackers) plus an offset, in
// the world frame or in the target's own frame. Nobody knows the target's
// motion in advance: each tick the reference learns the target's newest pose
// (Reference::advance) and
//   1. estimates its velocity (TargetFilter, constant-velocity Kalman filter)
//      and, optionally, predicts it over a known latency (predict_s);
//   2. adds the offset and picks the yaw (fixed, facing the target, or the
//      target's own, plus yaw_rad);
//   3. clamps that point to the geofence minus a margin (FenceBox);
//   4. chases it with bounded speed, acceleration and yaw rate
//      (ReferenceLimiter), so that no jump of the target becomes a jump of the
//      drone; w_dot is the limited reference's own velocity, which the NMPC's
//      feed-forwards (control.nmpc.feedforward_*) use.
// Target stale (no pose for stale_s) -> hold the last safe point; still stale
// after lost_grace_s -> ReferenceSample::abort (the supervisor lands); target
// back within that -> resume. Each transition is an event with its reason.
// Pure: virtual time, no I/O, no allocation after construction.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "quadtrack/control/follow/fence_box.hpp"
#include "quadtrack/control/follow/follow_schema.hpp"
#include "quadtrack/control/follow/reference_limiter.hpp"
#include "quadtrack/control/follow/target_filter.hpp"
#include "quadtrack/control/reference/reference.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::control {

enum class OffsetFrame : std::uint8_t { kWorld, kTarget };
enum class FollowYaw : std::uint8_t {
  kFixed,   // yaw_rad
  kFace,    // toward the target (from the reference's position), plus yaw_rad
  kTarget,  // the target's own yaw, plus yaw_rad
};
const char* to_string(OffsetFrame frame);
const char* to_string(FollowYaw yaw);

struct FollowSettings {
  // the name in mocap.extra_trackers (the daemon resolves it)
  std::string tracker{kFollowSchema.text("tracker")};
  Eigen::Vector3d offset_m = FenceBox::corner(kFollowSchema.list<3>("offset_m"));
  OffsetFrame offset_frame = OffsetFrame::kWorld;
  FollowYaw yaw = FollowYaw::kFixed;
  double yaw_rad = kFollowSchema.number("yaw_rad");
  LimiterSettings limits;  // max_speed_mps, max_accel_mps2, gain_per_s
  double max_yaw_rate_rad_s = kFollowSchema.number("max_yaw_rate_rad_s");
  // predict the target this far ahead (the known latency)
  double predict_s = kFollowSchema.number("predict_s");
  double stale_s = kFollowSchema.number("stale_s");            // no target pose for this long: hold
  double lost_grace_s = kFollowSchema.number("lost_grace_s");  // held this long: abort (land)
  TargetFilterSettings filter;
  FenceBox fence;  // the geofence (geofence.*); the reference stays fence_margin_m inside it
  // Room to stop: the geofence acts on position + velocity x geofence.braking_time_ms
  // (0.5 s), so at the follow's 0.5 m/s the drone needs 0.25 m, plus its overshoot.
  double fence_margin_m = kFollowSchema.number("fence_margin_m");

  // Reads `<prefix>.*` (prefix e.g. "mission.follow") and the top-level
  // `geofence.*`; throws config::ConfigError naming the key. `validate_fence`:
  // the fence minus the margin must not be empty (checked for a follow mission).
  static FollowSettings from_config(const config::Config& config, const std::string& prefix,
                                    bool validate_fence);
};

enum class FollowState : std::uint8_t {
  kIdle,      // not flown (idle, hold, hover, another mission): w is the vehicle's pose
  kWaiting,   // flown, but no fresh target yet: holding where the mission started
  kTracking,  // following the target
  kHolding,   // target stale: holding the last safe point
  kLost,      // stale beyond lost_grace_s: holding, abort (land)
};
const char* to_string(FollowState state);

enum class FollowReason : std::uint8_t {
  kNone,
  kStarted,         // flown from now on (target fresh)
  kNoTarget,        // flown from now on, without a fresh target
  kStopped,         // not flown any more
  kTargetAcquired,  // the first fresh target of this mission
  kTargetStale,     // no target pose for stale_s
  kTargetBack,      // fresh again within lost_grace_s
  kTargetLost,      // stale for lost_grace_s more
  kTargetJump,      // a pose far from the prediction restarted the filter
  kFenceReached,    // the offset target is outside the fence: the reference stops at it
  kFenceLeft,       // the offset target is inside the fence again
};
const char* to_string(FollowReason reason);

struct FollowEvent {
  FollowState from = FollowState::kIdle;
  FollowState to = FollowState::kIdle;
  FollowReason reason = FollowReason::kNone;
  double t_s = 0;
};

struct FollowStatus {
  FollowState state = FollowState::kIdle;
  bool has_target = false;   // a target pose has ever arrived
  double target_age_s = -1;  // since the newest target pose (-1: none yet)
  double target_speed_mps = 0;
  Target target = Target::Zero();   // the filtered (and predicted) target pose
  Target desired = Target::Zero();  // target + offset, before the fence and the limits
  bool fence_clamped = false;       // the desired point was outside the fence
  bool speed_limited = false;       // the limiter is at max_speed ...
  bool accel_limited = false;       // ... or at max_accel
  std::uint64_t observations = 0;   // target poses used
  std::uint64_t ignored = 0;        // target poses refused (out of order, not finite)
  std::uint64_t restarts = 0;       // filter restarts (jumps, gaps)
  // The events of the last advance() (at most kMaxEvents), and all so far.
  static constexpr int kMaxEvents = 4;
  std::array<FollowEvent, kMaxEvents> events{};
  int event_count = 0;
  std::uint64_t events_total = 0;
};

class FollowReference final : public Reference {
 public:
  explicit FollowReference(const FollowSettings& settings);

  void advance(const ReferenceTick& tick) override;
  ReferenceSample sample(double /*t*/) const override { return sample_; }
  const char* name() const override { return "follow"; }
  bool known_in_advance() const override { return false; }

  const FollowStatus& status() const { return status_; }
  const FollowSettings& settings() const { return settings_; }

 private:
  void enter(FollowState next, FollowReason reason, double t_s);
  void event(FollowReason reason, double t_s);  // without a state change
  double yaw_target(const Eigen::Vector3d& from, const Target& target, double previous) const;

  FollowSettings settings_;
  FenceBox box_;  // the fence minus the margin
  TargetFilter filter_;
  ReferenceLimiter limiter_;
  FollowStatus status_;
  ReferenceSample sample_;
  bool has_last_t_ = false;
  double last_t_ = 0;
  double state_since_ = 0;
  Eigen::Vector3d hold_point_ = Eigen::Vector3d::Zero();
  double yaw_ = 0;          // the reference's yaw (unwrapped, rate limited)
  double yaw_desired_ = 0;  // the last desired yaw (kept while facing is undefined)
  bool acquired_ = false;   // a fresh target was seen in this flown stretch
  int segment_ = 0;
};

}  // namespace quadtrack::control
