#include "quadtrack/estimation/state_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "quadtrack/config/config.hpp"
#include "quadtrack/estimation/angle.hpp"

namespace quadtrack::estimation {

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
  }
  return "?";
}

EstimatorSettings EstimatorSettings::from_config(const config::Config& config,
                                                 const std::string& prefix) {
  const EstimatorSettings d;
  EstimatorSettings s;
  const std::string source = config.get_enum(
      prefix + ".velocity_source", to_string(d.velocity_source), {"mocap", "navdata", "auto"});
  s.velocity_source = source == "mocap"     ? VelocitySource::kMocap
                      : source == "navdata" ? VelocitySource::kNavdata
                                            : VelocitySource::kAuto;
  s.velocity_cutoff_hz =
      config.get_double(prefix + ".velocity_cutoff_hz", d.velocity_cutoff_hz, 0.1, 1000);
  s.min_dt_s = config.get_double(prefix + ".min_dt_s", d.min_dt_s, 0, 1);
  s.max_dt_s = config.get_double(prefix + ".max_dt_s", d.max_dt_s, 1e-3, 10);
  if (s.max_dt_s <= s.min_dt_s) {
    throw config::ConfigError(prefix + ".max_dt_s", "must be greater than " + prefix + ".min_dt_s");
  }
  s.pose_timeout_s = config.get_double(prefix + ".pose_timeout_s", d.pose_timeout_s, 1e-3, 10);
  s.velocity_timeout_s =
      config.get_double(prefix + ".velocity_timeout_s", d.velocity_timeout_s, 1e-3, 10);
  return s;
}

StateEstimator::StateEstimator(const EstimatorSettings& settings) : settings_(settings) {}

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
  ++counters_.poses;
  MeasurementResult result = MeasurementResult::kAccepted;
  PoseMeasurement unwrapped = pose;
  if (has_pose_) unwrapped.psi = pose_.psi + wrap_angle(pose.psi - pose_.psi);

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
  return MeasurementResult::kAccepted;
}

EstimateStatus StateEstimator::update(const EstimatorInput& in, Estimate& out) {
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
  out.x(kX) = pose_.x;
  out.x(kY) = pose_.y;
  out.x(kZ) = pose_.z;
  out.x(kPsi) = pose_.psi;
  out.pose_age_s = t_s - pose_.t_s;

  const bool navdata_fresh = has_velocity_ && t_s - velocity_.t_s <= settings_.velocity_timeout_s;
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
