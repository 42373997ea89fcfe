#include "quadtrack/control/follow/follow_reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/control/follow/follow_schema.hpp"
#include "quadtrack/estimation/angle.hpp"

namespace quadtrack::control {

namespace {
// Facing a target closer than this (horizontally) is undefined: keep the yaw.
constexpr double kFaceMinDistanceM = 0.3;
}  // namespace

const char* to_string(OffsetFrame frame) {
  return frame == OffsetFrame::kWorld ? "world" : "target";
}

const char* to_string(FollowYaw yaw) {
  switch (yaw) {
    case FollowYaw::kFixed:
      return "fixed";
    case FollowYaw::kFace:
      return "face";
    case FollowYaw::kTarget:
      return "target";
  }
  return "?";
}

const char* to_string(FollowState state) {
  switch (state) {
    case FollowState::kIdle:
      return "idle";
    case FollowState::kWaiting:
      return "waiting";
    case FollowState::kTracking:
      return "tracking";
    case FollowState::kHolding:
      return "holding";
    case FollowState::kLost:
      return "lost";
  }
  return "?";
}

const char* to_string(FollowReason reason) {
  switch (reason) {
    case FollowReason::kNone:
      return "none";
    case FollowReason::kStarted:
      return "started";
    case FollowReason::kNoTarget:
      return "no_target";
    case FollowReason::kStopped:
      return "stopped";
    case FollowReason::kTargetAcquired:
      return "target_acquired";
    case FollowReason::kTargetStale:
      return "target_stale";
    case FollowReason::kTargetBack:
      return "target_back";
    case FollowReason::kTargetLost:
      return "target_lost";
    case FollowReason::kTargetJump:
      return "target_jump";
    case FollowReason::kFenceReached:
      return "fence_reached";
    case FollowReason::kFenceLeft:
      return "fence_left";
  }
  return "?";
}

FollowSettings FollowSettings::from_config(const config::Config& c, const std::string& prefix,
                                           bool validate_fence) {
  const config::SchemaReader r(c, kFollowSchema, prefix);
  FollowSettings s;
  s.tracker = r.text("tracker");
  if (s.tracker.empty()) throw config::ConfigError(r.key("tracker"), "must not be empty");
  s.offset_m = FenceBox::corner(r.list<3>("offset_m"));
  s.offset_frame =
      r.choice("offset_frame") == "target" ? OffsetFrame::kTarget : OffsetFrame::kWorld;
  const std::string yaw = r.choice("yaw");
  s.yaw = yaw == "face"     ? FollowYaw::kFace
          : yaw == "target" ? FollowYaw::kTarget
                            : FollowYaw::kFixed;
  s.yaw_rad = r.number("yaw_rad");
  s.limits.max_speed_mps = r.number("max_speed_mps");
  s.limits.max_accel_mps2 = r.number("max_accel_mps2");
  s.limits.gain_per_s = r.number("gain_per_s");
  s.max_yaw_rate_rad_s = r.number("max_yaw_rate_rad_s");
  s.predict_s = r.number("predict_s");
  s.stale_s = r.number("stale_s");
  s.lost_grace_s = r.number("lost_grace_s");
  s.filter.position_noise_m = r.number("filter.position_noise_m");
  s.filter.yaw_noise_rad = r.number("filter.yaw_noise_rad");
  s.filter.accel_noise = r.number("filter.accel_noise");
  s.filter.yaw_accel_noise = r.number("filter.yaw_accel_noise");
  s.filter.reset_jump_m = r.number("filter.reset_jump_m");
  s.filter.reset_gap_s = r.number("filter.reset_gap_s");
  s.fence_margin_m = r.number("fence_margin_m");

  s.fence = FenceBox::from_config(c);
  for (int i = 0; i < 3; ++i) {
    if (validate_fence && s.fence.enabled &&
        !(s.fence.max(i) - s.fence.min(i) > 2.0 * s.fence_margin_m))
      throw config::ConfigError(r.key("fence_margin_m"),
                                std::to_string(s.fence_margin_m) +
                                    " leaves nothing of the geofence on axis " + std::to_string(i) +
                                    " (it must be under half the fence's extent)");
  }
  return s;
}

FollowReference::FollowReference(const FollowSettings& settings)
    : settings_(settings),
      box_(settings.fence.shrunk(settings.fence_margin_m)),
      filter_(settings.filter),
      limiter_(settings.limits) {}

void FollowReference::enter(FollowState next, FollowReason reason, double t_s) {
  const FollowState from = status_.state;
  status_.state = next;
  state_since_ = t_s;
  if (status_.event_count < FollowStatus::kMaxEvents)
    status_.events[static_cast<std::size_t>(status_.event_count++)] = {from, next, reason, t_s};
  ++status_.events_total;
}

void FollowReference::event(FollowReason reason, double t_s) {
  if (status_.event_count < FollowStatus::kMaxEvents)
    status_.events[static_cast<std::size_t>(status_.event_count++)] = {status_.state, status_.state,
                                                                       reason, t_s};
  ++status_.events_total;
}

double FollowReference::yaw_target(const Eigen::Vector3d& from, const Target& target,
                                   double previous) const {
  switch (settings_.yaw) {
    case FollowYaw::kFixed:
      return settings_.yaw_rad;
    case FollowYaw::kTarget:
      return target(3) + settings_.yaw_rad;
    case FollowYaw::kFace: {
      const double dx = target(0) - from(0), dy = target(1) - from(1);
      if (std::hypot(dx, dy) < kFaceMinDistanceM) return previous;
      return std::atan2(dy, dx) + settings_.yaw_rad;
    }
  }
  return previous;
}

void FollowReference::advance(const ReferenceTick& k) {
  status_.event_count = 0;
  const double t = k.t_s;
  const double dt = has_last_t_ ? std::clamp(t - last_t_, 0.0, 0.1) : 0.0;
  has_last_t_ = true;
  last_t_ = t;

  if (k.has_target) {
    const TargetFilterResult r = filter_.observe(k.target);
    if (r == TargetFilterResult::kIgnored) {
      ++status_.ignored;
    } else {
      ++status_.observations;
    }
    if (r == TargetFilterResult::kRestartedJump || r == TargetFilterResult::kRestartedGap)
      ++status_.restarts;
    if (r == TargetFilterResult::kRestartedJump && status_.state != FollowState::kIdle)
      event(FollowReason::kTargetJump, t);
  }
  status_.has_target = filter_.initialized();
  status_.target_age_s = filter_.initialized() ? t - filter_.time() : -1.0;
  status_.target_speed_mps = filter_.initialized() ? filter_.speed_mps() : 0.0;
  const bool fresh = filter_.initialized() && status_.target_age_s <= settings_.stale_s;

  if (!k.active) {
    if (status_.state != FollowState::kIdle) enter(FollowState::kIdle, FollowReason::kStopped, t);
    // Not flown: w is the vehicle's own pose, so that a mission started now
    // starts where the vehicle is (the supervisor's start point).
    if (k.vehicle_valid) sample_.w = k.vehicle;
    sample_.w_dot.setZero();
    sample_.segment = segment_;
    sample_.abort = false;
    status_.fence_clamped = status_.speed_limited = status_.accel_limited = false;
    return;
  }

  if (status_.state == FollowState::kIdle) {
    // Flown from now on: from the vehicle, at its velocity, so nothing jumps.
    limiter_.reset(k.vehicle.head<3>(), k.vehicle_velocity);
    yaw_ = yaw_desired_ = k.vehicle(3);
    hold_point_ = k.vehicle.head<3>();
    Eigen::Vector3d unused = Eigen::Vector3d::Zero();
    box_.clamp(hold_point_, unused);
    acquired_ = fresh;
    ++segment_;
    enter(fresh ? FollowState::kTracking : FollowState::kWaiting,
          fresh ? FollowReason::kStarted : FollowReason::kNoTarget, t);
  } else {
    const double held_s = t - state_since_;
    switch (status_.state) {
      case FollowState::kTracking:
        if (!fresh) {
          // Hold the last safe point: where the (fenced, limited) reference
          // comes to rest braking at max_accel from now, so it stops without
          // turning back.
          const Eigen::Vector3d v = limiter_.velocity();
          hold_point_ =
              limiter_.position() + v * (v.norm() / (2.0 * settings_.limits.max_accel_mps2));
          Eigen::Vector3d unused = Eigen::Vector3d::Zero();
          box_.clamp(hold_point_, unused);
          ++segment_;
          enter(FollowState::kHolding, FollowReason::kTargetStale, t);
        }
        break;
      case FollowState::kWaiting:
      case FollowState::kHolding:
        if (fresh) {
          ++segment_;
          enter(FollowState::kTracking,
                acquired_ ? FollowReason::kTargetBack : FollowReason::kTargetAcquired, t);
          acquired_ = true;
        } else if (held_s >= settings_.lost_grace_s) {
          enter(FollowState::kLost, FollowReason::kTargetLost, t);
        }
        break;
      case FollowState::kLost:  // latched until not flown: the supervisor lands
      case FollowState::kIdle:
        break;
    }
  }

  // The desired point: the offset target while tracking, else the hold point.
  Eigen::Vector3d p_des = hold_point_;
  Eigen::Vector3d v_des = Eigen::Vector3d::Zero();
  double yaw_des = yaw_desired_;
  double yaw_rate_des = 0;
  if (status_.state == FollowState::kTracking) {
    const Target target = filter_.pose_at(t + settings_.predict_s);
    const Target vt = filter_.velocity();
    status_.target = target;
    Eigen::Vector3d offset = settings_.offset_m;
    Eigen::Vector3d offset_rate = Eigen::Vector3d::Zero();
    if (settings_.offset_frame == OffsetFrame::kTarget) {
      const double c = std::cos(target(3)), s = std::sin(target(3));
      offset =
          Eigen::Vector3d(c * offset(0) - s * offset(1), s * offset(0) + c * offset(1), offset(2));
      offset_rate = vt(3) * Eigen::Vector3d(-offset(1), offset(0), 0.0);
    }
    p_des = target.head<3>() + offset;
    v_des = vt.head<3>() + offset_rate;
    yaw_des = yaw_target(limiter_.position(), target, yaw_desired_);
    if (settings_.yaw == FollowYaw::kTarget) yaw_rate_des = vt(3);
  }
  yaw_desired_ = yaw_des;
  status_.desired << p_des, yaw_des;
  const bool clamped = box_.clamp(p_des, v_des);
  if (status_.state == FollowState::kTracking && clamped != status_.fence_clamped)
    event(clamped ? FollowReason::kFenceReached : FollowReason::kFenceLeft, t);
  status_.fence_clamped = clamped && status_.state == FollowState::kTracking;

  const Eigen::Vector3d before = limiter_.position();
  const LimiterStep step = limiter_.step(p_des, v_des, dt, &box_);
  status_.speed_limited = step.speed_limited;
  status_.accel_limited = step.accel_limited;
  // Never across the box: an axis that was inside stays inside (the desired
  // point is inside, so this only catches an overshoot).
  Eigen::Vector3d p = limiter_.position(), v = limiter_.velocity();
  bool crossed = false;
  for (int i = 0; i < 3 && box_.enabled; ++i) {
    const bool was_inside = before(i) >= box_.min(i) && before(i) <= box_.max(i);
    if (was_inside && (p(i) < box_.min(i) || p(i) > box_.max(i))) {
      p(i) = std::clamp(p(i), box_.min(i), box_.max(i));
      v(i) = 0.0;
      crossed = true;
    }
  }
  if (crossed) limiter_.set(p, v);

  // Yaw: toward the desired yaw (shortest way) at most max_yaw_rate.
  const double yaw_error = estimation::wrap_angle(yaw_des - yaw_);
  const double yaw_rate = std::clamp(yaw_rate_des + settings_.limits.gain_per_s * yaw_error,
                                     -settings_.max_yaw_rate_rad_s, settings_.max_yaw_rate_rad_s);
  yaw_ += yaw_rate * dt;

  sample_.w << limiter_.position(), yaw_;
  sample_.w_dot << limiter_.velocity(), yaw_rate;
  sample_.segment = segment_;
  sample_.finished = false;
  sample_.abort = status_.state == FollowState::kLost;
}

}  // namespace quadtrack::control
