#include "quadtrack/control/follow/target_filter.hpp"

#include <cmath>

#include "quadtrack/estimation/angle.hpp"

namespace quadtrack::control {

const char* to_string(TargetFilterResult result) {
  switch (result) {
    case TargetFilterResult::kCorrected:
      return "corrected";
    case TargetFilterResult::kStarted:
      return "started";
    case TargetFilterResult::kRestartedJump:
      return "restarted_jump";
    case TargetFilterResult::kRestartedGap:
      return "restarted_gap";
    case TargetFilterResult::kIgnored:
      return "ignored";
  }
  return "?";
}

TargetFilter::TargetFilter(const TargetFilterSettings& settings) : settings_(settings) {}

void TargetFilter::start(const TargetObservation& o) {
  t_ = o.t_s;
  const double sv = settings_.initial_velocity_std_mps;
  for (int i = 0; i < 4; ++i) {
    Axis& a = axes_[static_cast<std::size_t>(i)];
    const double sp = i == 3 ? settings_.yaw_noise_rad : settings_.position_noise_m;
    a.x << o.pose(i), 0.0;
    a.p << sp * sp, 0.0, 0.0, sv * sv;
  }
  initialized_ = true;
}

void TargetFilter::predict(Axis& a, double dt, double q) const {
  // x' = F x, P' = F P F' + Q for white acceleration of density q.
  Eigen::Matrix2d f;
  f << 1.0, dt, 0.0, 1.0;
  Eigen::Matrix2d qm;
  const double q2 = q * q;
  qm << q2 * dt * dt * dt / 3.0, q2 * dt * dt / 2.0, q2 * dt * dt / 2.0, q2 * dt;
  a.x = f * a.x;
  a.p = f * a.p * f.transpose() + qm;
}

void TargetFilter::correct(Axis& a, double z, double r) const {
  const double s = a.p(0, 0) + r * r;
  const Eigen::Vector2d k = a.p.col(0) / s;
  const double innovation = z - a.x(0);
  a.x += k * innovation;
  const Eigen::Matrix2d i_kh = Eigen::Matrix2d::Identity() - k * Eigen::RowVector2d(1.0, 0.0);
  a.p = i_kh * a.p;
  a.p = 0.5 * (a.p + a.p.transpose());
}

TargetFilterResult TargetFilter::observe(const TargetObservation& o) {
  if (!o.pose.allFinite() || !std::isfinite(o.t_s)) return TargetFilterResult::kIgnored;
  if (!initialized_) {
    start(o);
    return TargetFilterResult::kStarted;
  }
  if (!(o.t_s > t_)) return TargetFilterResult::kIgnored;
  const double dt = o.t_s - t_;
  if (dt > settings_.reset_gap_s) {
    start(o);
    return TargetFilterResult::kRestartedGap;
  }
  const Target predicted = pose_at(o.t_s);
  if ((o.pose.head<3>() - predicted.head<3>()).norm() > settings_.reset_jump_m) {
    start(o);
    return TargetFilterResult::kRestartedJump;
  }
  for (int i = 0; i < 4; ++i) {
    Axis& a = axes_[static_cast<std::size_t>(i)];
    const bool yaw = i == 3;
    predict(a, dt, yaw ? settings_.yaw_accel_noise : settings_.accel_noise);
    // Yaw on the branch of the prediction, so the filter's yaw stays continuous.
    const double z = yaw ? a.x(0) + estimation::wrap_angle(o.pose(3) - a.x(0)) : o.pose(i);
    correct(a, z, yaw ? settings_.yaw_noise_rad : settings_.position_noise_m);
  }
  t_ = o.t_s;
  return TargetFilterResult::kCorrected;
}

Target TargetFilter::pose_at(double t_s) const {
  Target pose = Target::Zero();
  if (!initialized_) return pose;
  const double dt = t_s - t_;
  for (int i = 0; i < 4; ++i) {
    const Axis& a = axes_[static_cast<std::size_t>(i)];
    pose(i) = a.x(0) + a.x(1) * dt;
  }
  return pose;
}

Target TargetFilter::velocity() const {
  Target v = Target::Zero();
  if (!initialized_) return v;
  for (int i = 0; i < 4; ++i) v(i) = axes_[static_cast<std::size_t>(i)].x(1);
  return v;
}

}  // namespace quadtrack::control
