#include "quadtrack/control/follow/follow_reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "quadtrack/config/config.hpp"
#include "quadtrack/estimation/angle.hpp"

namespace quadtrack::control {

namespace {
constexpr double kPi = std::numbers::pi;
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
  const FollowSettings d;
  FollowSettings s;
  s.tracker = c.get_string(prefix + ".tracker", d.tracker);
  if (s.tracker.empty()) throw config::ConfigError(prefix + ".tracker", "must not be empty");
  const auto off =
      c.get_doubles(prefix + ".offset_m", {d.offset_m(0), d.offset_m(1), d.offset_m(2)}, -100, 100);
  s.offset_m = Eigen::Vector3d(off[0], off[1], off[2]);
  s.offset_frame = c.get_enum(prefix + ".offset_frame", "world", {"world", "target"}) == "target"
                       ? OffsetFrame::kTarget
                       : OffsetFrame::kWorld;
  const std::string yaw = c.get_enum(prefix + ".yaw", "fixed", {"fixed", "face", "target"});
  s.yaw = yaw == "face"     ? FollowYaw::kFace
          : yaw == "target" ? FollowYaw::kTarget
                            : FollowYaw::kFixed;
  s.yaw_rad = c.get_double(prefix + ".yaw_rad", d.yaw_rad, -kPi, kPi);
  s.limits.max_speed_mps =
      c.get_double(prefix + ".max_speed_mps", d.limits.max_speed_mps, 0.01, 10);
  s.limits.max_accel_mps2 =
      c.get_double(prefix + ".max_accel_mps2", d.limits.max_accel_mps2, 0.01, 20);
  s.limits.gain_per_s = c.get_double(prefix + ".gain_per_s", d.limits.gain_per_s, 0.01, 100);
  s.max_yaw_rate_rad_s =
      c.get_double(prefix + ".max_yaw_rate_rad_s", d.max_yaw_rate_rad_s, 0.01, 10);
  s.predict_s = c.get_double(prefix + ".predict_s", d.predict_s, 0, 1);
  s.stale_s = c.get_double(prefix + ".stale_s", d.stale_s, 0.005, 10);
  s.lost_grace_s = c.get_double(prefix + ".lost_grace_s", d.lost_grace_s, 0, 600);
  const std::string f = prefix + ".filter.";
  s.filter.position_noise_m =
      c.get_double(f + "position_noise_m", d.filter.position_noise_m, 1e-6, 1);
  s.filter.yaw_noise_rad = c.get_double(f + "yaw_noise_rad", d.filter.yaw_noise_rad, 1e-6, 1);
  s.filter.accel_noise = c.get_double(f + "accel_noise", d.filter.accel_noise, 1e-6, 1000);
  s.filter.yaw_accel_noise =
      c.get_double(f + "yaw_accel_noise", d.filter.yaw_accel_noise, 1e-6, 1000);
  s.filter.reset_jump_m = c.get_double(f + "reset_jump_m", d.filter.reset_jump_m, 0.01, 100);
  s.filter.reset_gap_s = c.get_double(f + "reset_gap_s", d.filter.reset_gap_s, 0.01, 60);
  s.filter.initial_velocity_std_mps = d.filter.initial_velocity_std_mps;
  s.fence_margin_m = c.get_double(prefix + ".fence_margin_m", d.fence_margin_m, 0, 10);

  s.fence = FenceBox::from_config(c);
  for (int i = 0; i < 3; ++i) {
    if (validate_fence && s.fence.enabled &&
        !(s.fence.max(i) - s.fence.min(i) > 2.0 * s.fence_margin_m))
      throw config::ConfigError(prefix + ".fence_margin_m",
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
