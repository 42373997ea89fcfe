#include "quadtrack/daemon/frame_monitor.hpp"

#include <Eigen/Geometry>
#include <cstdio>

namespace quadtrack::daemon {

FrameMonitor::FrameMonitor(const FrameCheckSettings& settings)
    : mean_(SustainedMeanSettings{settings.window_s, settings.velocity_max_m_s, settings.sustain_s}) {
  message_[0] = '\0';
}

void FrameMonitor::reset() {
  mean_.clear();
  message_[0] = '\0';
}

bool FrameMonitor::update(const MonitorInput& in) {
  if (mean_.latched()) return true;
  if (!in.active || !in.has_mocap_velocity) {
    mean_.restart();  // a gap: the next window starts afresh
    return false;
  }
  if (!in.new_navdata) return false;
  const Eigen::Vector2d navdata(in.vx_m_s, in.vy_m_s);
  const Eigen::Vector2d mocap = Eigen::Rotation2Dd(-in.yaw_rad) * in.mocap_velocity.head<2>();
  if (!mean_.add(in.t_s, navdata - mocap, navdata)) return false;
  const SustainedMeanSettings& s = mean_.settings();
  const Eigen::Vector2d nav = mean_.reference_mean();
  const Eigen::Vector2d moc = nav - mean_.mean();
  std::snprintf(message_.data(), message_.size(),
                "frame mismatch in flight: navdata body velocity (%.2f, %.2f) m/s, mocap's "
                "(%.2f, %.2f) m/s for %.1f s (limit %.2f m/s): the tracker no longer follows "
                "this drone (a marker set swapped, another object with its name?); hovering, "
                "then landing",
                nav.x(), nav.y(), moc.x(), moc.y(), mean_.above_for_s(in.t_s) + s.window_s,
                s.limit);
  return true;
}

}  // namespace quadtrack::daemon
