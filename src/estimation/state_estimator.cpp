#include "quadtrack/estimation/state_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/estimation/angle.hpp"
#include "quadtrack/estimation/estimator_schema.hpp"

namespace quadtrack::estimation {

const char* to_string(EstimatorType type) {
  return type == EstimatorType::kKalman ? "kalman" : "differencing";
}

const char* to_string(VelocitySource source) {
  switch (source) {
    case VelocitySource::kMocap:
      return "mocap";
    case VelocitySource::kNavdata:
      return "navdata";
    case VelocitySource::kAuto:
      return "auto";
  }
  return "?";
}

const char* to_string(MeasurementResult result) {
  switch (result) {
    case MeasurementResult::kNone:
      return "none";
    case MeasurementResult::kAccepted:
      return "accepted";
    case MeasurementResult::kAcceptedAfterGap:
      return "accepted_after_gap";
    case MeasurementResult::kNonFinite:
      return "non_finite";
    case MeasurementResult::kNotNewer:
      return "not_newer";
    case MeasurementResult::kJump:
      return "jump";
    case MeasurementResult::kRelocated:
      return "relocated";
  }
  return "?";
}

const char* to_string(EstimateStatus status) {
  switch (status) {
    case EstimateStatus::kOk:
      return "ok";
    case EstimateStatus::kNoPose:
      return "no_pose";
    case EstimateStatus::kPoseStale:
      return "pose_stale";
    case EstimateStatus::kVelocityStale:
      return "velocity_stale";
    case EstimateStatus::kNotFinite:
      return "not_finite";
  }
  return "?";
}

EstimatorSettings EstimatorSettings::from_config(const config::Config& config,
                                                 const std::string& prefix) {
  const config::SchemaReader r(config, kEstimatorSchema, prefix);
  EstimatorSettings s;
  s.type = r.choice("type") == "kalman" ? EstimatorType::kKalman : EstimatorType::kDifferencing;
  const std::string source = r.choice("velocity_source");
  s.velocity_source = source == "mocap"     ? VelocitySource::kMocap
                      : source == "navdata" ? VelocitySource::kNavdata
                                            : VelocitySource::kAuto;
  s.velocity_cutoff_hz = r.number("velocity_cutoff_hz");
  s.min_dt_s = r.number("min_dt_s");
  s.max_dt_s = r.number("max_dt_s");
  if (s.max_dt_s <= s.min_dt_s) {
    throw config::ConfigError(r.key("max_dt_s"), "must be greater than " + r.key("min_dt_s"));
  }
  s.pose_timeout_s = r.number("pose_timeout_s");
  s.velocity_timeout_s = r.number("velocity_timeout_s");
  s.latency_compensation_s = r.number("latency_compensation_s");
  KalmanSettings& sk = s.kalman;
  sk.position_noise_m = r.number("kalman.position_noise_m");
  sk.yaw_noise_rad = r.number("kalman.yaw_noise_rad");
  sk.velocity_noise_mps = r.number("kalman.velocity_noise_mps");
  sk.position_process_noise = r.number("kalman.position_process_noise");
  sk.yaw_process_noise = r.number("kalman.yaw_process_noise");
  sk.velocity_process_noise = r.number("kalman.velocity_process_noise");
  sk.initial_velocity_std_mps = r.number("kalman.initial_velocity_std_mps");
  s.jump_gate = JumpGateSettings::from_config(config, prefix + ".jump_gate");
  return s;
}

StateEstimator::StateEstimator(const EstimatorSettings& settings)
    : settings_(settings),
      model_(settings.model),
      jump_gate_(settings.jump_gate),
      kalman_(settings.kalman, settings.model) {}

void StateEstimator::reset() {
  const EstimatorSettings settings = settings_;
  *this = StateEstimator(settings);
}

MeasurementResult StateEstimator::add_pose(const PoseMeasurement& pose) {
  if (!std::isfinite(pose.t_s) || !std::isfinite(pose.x) || !std::isfinite(pose.y) ||
      !std::isfinite(pose.z) || !std::isfinite(pose.psi)) {
    ++counters_.rejected_non_finite;
    return MeasurementResult::kNonFinite;
  }
  if (has_pose_ && !(pose.t_s > pose_.t_s)) {
    ++counters_.rejected_not_newer;
    return MeasurementResult::kNotNewer;
  }
  const JumpVerdict verdict = jump_gate_.check(pose);
  if (verdict == JumpVerdict::kReject) {
    ++counters_.rejected_jump;
    return MeasurementResult::kJump;
  }
  const bool relocated = verdict == JumpVerdict::kRelocate;
  ++counters_.poses;
  MeasurementResult result = MeasurementResult::kAccepted;
  if (relocated) {
    ++counters_.relocations;
    result = MeasurementResult::kRelocated;
  }
  PoseMeasurement unwrapped = pose;
  if (has_pose_) unwrapped.psi = pose_.psi + wrap_angle(pose.psi - pose_.psi);

  if (settings_.type == EstimatorType::kKalman) {
    const bool after_gap = has_pose_ && pose.t_s - pose_.t_s > settings_.max_dt_s;
    if (relocated) {
      // Nothing of the old track's velocity or covariance holds here.
      add_pose_kalman(unwrapped, true);
    } else if (after_gap) {
      ++counters_.gaps;
      result = MeasurementResult::kAcceptedAfterGap;
      add_pose_kalman(unwrapped, true);
    } else {
      add_pose_kalman(unwrapped, false);
    }
    pose_ = unwrapped;
    has_pose_ = true;
    return result;
  }

  if (relocated) {
    has_anchor_ = false;  // a difference across the re-location is no velocity
    has_mocap_velocity_ = false;
  }
  const double dt = has_anchor_ ? pose.t_s - anchor_t_ : 0.0;
  if (has_anchor_ && dt > settings_.max_dt_s) {
    // Too long a gap: a difference over it says little about the velocity now.
    ++counters_.gaps;
    result = MeasurementResult::kAcceptedAfterGap;
    has_anchor_ = false;
    has_mocap_velocity_ = false;
  }
  if (!has_anchor_) {
    has_anchor_ = true;
    anchor_t_ = pose.t_s;
    anchor_x_ = pose.x;
    anchor_y_ = pose.y;
  } else if (dt >= settings_.min_dt_s) {
    const double raw_vx = (pose.x - anchor_x_) / dt;
    const double raw_vy = (pose.y - anchor_y_) / dt;
    if (!has_mocap_velocity_) {
      vx_W_ = raw_vx;
      vy_W_ = raw_vy;
      has_mocap_velocity_ = true;
    } else {
      // Exact first-order low-pass step for this dt.
      const double tau = 1.0 / (2.0 * std::numbers::pi * settings_.velocity_cutoff_hz);
      const double a = std::exp(-dt / tau);
      vx_W_ = a * vx_W_ + (1.0 - a) * raw_vx;
      vy_W_ = a * vy_W_ + (1.0 - a) * raw_vy;
    }
    anchor_t_ = pose.t_s;
    anchor_x_ = pose.x;
    anchor_y_ = pose.y;
  }
  pose_ = unwrapped;
  has_pose_ = true;
  return result;
}

MeasurementResult StateEstimator::add_velocity(const VelocityMeasurement& velocity) {
  if (!std::isfinite(velocity.t_s) || !std::isfinite(velocity.vx_V) ||
      !std::isfinite(velocity.vy_V)) {
    ++counters_.rejected_non_finite;
    return MeasurementResult::kNonFinite;
  }
  if (has_velocity_ && !(velocity.t_s > velocity_.t_s)) {
    ++counters_.rejected_not_newer;
    return MeasurementResult::kNotNewer;
  }
  ++counters_.velocities;
  velocity_ = velocity;
  has_velocity_ = true;
  if (settings_.type == EstimatorType::kKalman) add_velocity_kalman(velocity);
  return MeasurementResult::kAccepted;
}

void StateEstimator::add_pose_kalman(const PoseMeasurement& pose, bool after_gap) {
  if (!kalman_.initialized() || after_gap || !kalman_.finite()) {
    State x0 = State::Zero();
    x0 << pose.x, pose.y, pose.z, pose.psi, 0.0, 0.0;
    kalman_.initialize(pose.t_s, x0, settings_.kalman.initial_velocity_std_mps);
    kalman_poses_ = 1;
    return;
  }
  kalman_.predict_to(pose.t_s, commands_, settings_.latency_compensation_s);
  kalman_.correct_pose(pose.x, pose.y, pose.z, pose.psi);
  ++kalman_poses_;
  if (!kalman_.finite()) {
    // An absurd input overflowed the filter: start again from this (finite) pose.
    State x0 = State::Zero();
    x0 << pose.x, pose.y, pose.z, pose.psi, 0.0, 0.0;
    kalman_.initialize(pose.t_s, x0, settings_.kalman.initial_velocity_std_mps);
    kalman_poses_ = 1;
  }
}

void StateEstimator::add_velocity_kalman(const VelocityMeasurement& velocity) {
  if (settings_.velocity_source == VelocitySource::kMocap || !kalman_.initialized()) return;
  // Long after the filter's last measurement its state is stale anyway (the
  // pose is older than pose_timeout_s); predicting over the whole gap would
  // stall this tick. Not fused; the next pose after a gap restarts the filter.
  if (velocity.t_s - kalman_.time() > std::max(settings_.pose_timeout_s, settings_.max_dt_s))
    return;
  // A velocity older than the filter's time is fused at that time (at most a tick apart).
  kalman_.predict_to(velocity.t_s, commands_, settings_.latency_compensation_s);
  kalman_.correct_velocity(velocity.vx_V, velocity.vy_V);
}

EstimateStatus StateEstimator::update(const EstimatorInput& in, Estimate& out) {
  // The command of the previous update acted from that update's time on.
  if (has_update_t_ && in.u.allFinite()) commands_.push(update_t_, in.u);
  if (!has_update_t_ || in.t_s > update_t_) update_t_ = in.t_s;
  has_update_t_ = true;
  out.pose_result = in.has_pose ? add_pose(in.pose) : MeasurementResult::kNone;
  out.velocity_result = in.has_velocity ? add_velocity(in.velocity) : MeasurementResult::kNone;
  return estimate(in.t_s, out);
}

EstimateStatus StateEstimator::estimate(double t_s, Estimate& out) const {
  using namespace model;
  out.velocity_from_navdata = false;
  if (!has_pose_) {
    out.x.setZero();
    out.pose_age_s = 0;
    out.status = EstimateStatus::kNoPose;
    return out.status;
  }
  out.pose_age_s = t_s - pose_.t_s;
  const bool navdata_fresh = has_velocity_ && t_s - velocity_.t_s <= settings_.velocity_timeout_s;
  const double latency = settings_.latency_compensation_s;

  if (settings_.type == EstimatorType::kKalman) {
    // The filter's state, predicted to t_s and on over the latency compensated.
    // Never further than pose_timeout_s past the filter's time: beyond that the
    // estimate is stale (the pose is at least that old), and an unbounded
    // horizon would cost one Euler step per 5 ms since the last measurement
    // on every tick (a daemon left without mocap spent ever more CPU on it).
    out.x = kalman_.state();
    const double until = std::min(t_s, kalman_.time() + settings_.pose_timeout_s);
    predict(model_, commands_, latency, kalman_.time(), until + latency, out.x);
    const bool navdata_used = settings_.velocity_source != VelocitySource::kMocap && navdata_fresh;
    out.velocity_from_navdata = navdata_used;
    const bool velocity_ok = settings_.velocity_source == VelocitySource::kNavdata
                                 ? navdata_fresh
                                 : kalman_poses_ >= 2 || navdata_used;
    if (!kalman_.finite() || !out.x.allFinite()) {
      out.status = EstimateStatus::kNotFinite;  // the filter restarts at the next pose
    } else if (out.pose_age_s > settings_.pose_timeout_s) {
      out.status = EstimateStatus::kPoseStale;
    } else if (!velocity_ok) {
      out.status = EstimateStatus::kVelocityStale;
    } else {
      out.status = EstimateStatus::kOk;
    }
    return out.status;
  }

  out.x(kX) = pose_.x;
  out.x(kY) = pose_.y;
  out.x(kZ) = pose_.z;
  out.x(kPsi) = pose_.psi;
  const bool use_navdata = settings_.velocity_source == VelocitySource::kNavdata ||
                           (settings_.velocity_source == VelocitySource::kAuto && navdata_fresh);
  bool velocity_ok = false;
  if (use_navdata) {
    velocity_ok = navdata_fresh;
    out.x(kVx) = has_velocity_ ? velocity_.vx_V : 0.0;
    out.x(kVy) = has_velocity_ ? velocity_.vy_V : 0.0;
    out.velocity_from_navdata = true;
  } else {
    // World to vehicle frame: rotate by -psi.
    const double c = std::cos(pose_.psi);
    const double s = std::sin(pose_.psi);
    out.x(kVx) = c * vx_W_ + s * vy_W_;
    out.x(kVy) = -s * vx_W_ + c * vy_W_;
    velocity_ok = has_mocap_velocity_;
  }
  if (latency > 0) predict(model_, commands_, latency, t_s, t_s + latency, out.x);

  if (out.pose_age_s > settings_.pose_timeout_s) {
    out.status = EstimateStatus::kPoseStale;
  } else if (!velocity_ok) {
    out.status = EstimateStatus::kVelocityStale;
  } else {
    out.status = EstimateStatus::kOk;
  }
  return out.status;
}

}  // namespace quadtrack::estimation
