#include "quadtrack/daemon/frame_tilt_monitor.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace quadtrack::daemon {

namespace {
constexpr double kDeg = 180.0 / std::numbers::pi;
}  // namespace

TiltMonitor::TiltMonitor(const FrameCheckSettings& settings)
    : mean_(SustainedMeanSettings{settings.window_s, settings.monitor_tilt_max_rad,
                                  settings.sustain_s}) {
  message_[0] = '\0';
}

void TiltMonitor::reset() {
  mean_.clear();
  message_[0] = '\0';
}

bool TiltMonitor::update(const TiltMonitorInput& in) {
  if (mean_.latched()) return true;
  if (!in.active) {
    mean_.restart();  // a gap: the next window starts afresh
    return false;
  }
  if (!in.new_navdata) return false;
  const Eigen::Vector2d navdata(in.navdata.roll, in.navdata.pitch);
  const Eigen::Vector2d mocap(in.mocap.roll - in.offset.roll, in.mocap.pitch - in.offset.pitch);
  Eigen::Vector2d e = navdata - mocap;
  e.x() = std::remainder(e.x(), 2 * std::numbers::pi);  // roll wraps at +-180 deg
  if (!mean_.add(in.t_s, e, navdata)) return false;
  const Eigen::Vector2d nav = mean_.reference_mean();
  const Eigen::Vector2d moc = nav - mean_.mean();
  std::snprintf(message_.data(), message_.size(),
                "frame mismatch in flight: navdata tilt roll %.1f, pitch %.1f deg, mocap's roll "
                "%.1f, pitch %.1f deg for %.1f s (limit %.1f deg): the rigid body does not lean "
                "with this drone (its forward axis off the drone's nose, or another object with "
                "its name?); hovering, then landing",
                nav.x() * kDeg, nav.y() * kDeg, moc.x() * kDeg, moc.y() * kDeg,
                mean_.above_for_s(in.t_s) + mean_.settings().window_s,
                mean_.settings().limit * kDeg);
  return true;
}

}  // namespace quadtrack::daemon
