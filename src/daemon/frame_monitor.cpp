#include "quadtrack/daemon/frame_monitor.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>

namespace quadtrack::daemon {

void FrameMonitor::clear_window() {
  head_ = count_ = 0;
  sum_.setZero();
  sum_navdata_.setZero();
  mean_.setZero();
  above_ = false;
}

void FrameMonitor::reset() {
  clear_window();
  mismatch_ = false;
  largest_ = 0;
  message_[0] = '\0';
}

bool FrameMonitor::update(const MonitorInput& in) {
  if (mismatch_) return true;
  if (!in.active || !in.has_mocap_velocity) {
    clear_window();  // a gap: the next window starts afresh
    return false;
  }
  if (!in.new_navdata) return false;
  const Eigen::Vector2d navdata(in.vx_m_s, in.vy_m_s);
  const Eigen::Vector2d mocap =
      Eigen::Rotation2Dd(-in.yaw_rad) * in.mocap_velocity.head<2>();
  const Eigen::Vector2d e = navdata - mocap;
  if (!e.allFinite()) return false;
  // Drop what left the window (and the oldest if full), then add.
  while (count_ > 0) {
    const Sample& oldest = window_[(head_ + kCapacity - count_) % kCapacity];
    if (count_ < kCapacity && in.t_s - oldest.t_s <= settings_.window_s) break;
    sum_ -= oldest.e;
    sum_navdata_ -= oldest.navdata;
    --count_;
  }
  window_[head_] = Sample{in.t_s, e, navdata};
  head_ = (head_ + 1) % kCapacity;
  ++count_;
  sum_ += e;
  sum_navdata_ += navdata;
  // Judged on a full window only (a window's worth of samples after a gap).
  const Sample& oldest = window_[(head_ + kCapacity - count_) % kCapacity];
  if (in.t_s - oldest.t_s < 0.5 * settings_.window_s) return false;
  mean_ = sum_ / static_cast<double>(count_);
  const double size = mean_.norm();
  largest_ = std::max(largest_, size);
  if (!(size <= settings_.velocity_max_m_s)) {
    if (!above_) {
      above_ = true;
      above_since_s_ = in.t_s;
    }
    if (in.t_s - above_since_s_ >= settings_.sustain_s) {
      mismatch_ = true;
      const Eigen::Vector2d nav = sum_navdata_ / static_cast<double>(count_);
      const Eigen::Vector2d moc = nav - mean_;
      std::snprintf(message_.data(), message_.size(),
                    "frame mismatch in flight: navdata body velocity (%.2f, %.2f) m/s, mocap's "
                    "(%.2f, %.2f) m/s for %.1f s (limit %.2f m/s): the tracker no longer follows "
                    "this drone (a marker set swapped, another object with its name?); hovering, "
                    "then landing",
                    nav.x(), nav.y(), moc.x(), moc.y(), in.t_s - above_since_s_ + settings_.window_s,
                    settings_.velocity_max_m_s);
    }
  } else {
    above_ = false;
  }
  return mismatch_;
}

}  // namespace quadtrack::daemon
