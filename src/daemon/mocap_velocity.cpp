#include "quadtrack/daemon/mocap_velocity.hpp"

namespace quadtrack::daemon {

void MocapVelocity::add(double t_s, const Eigen::Vector3d& position) {
  if (!(position.allFinite() && t_s == t_s)) return;
  if (count_ > 0 && t_s < at(0).t_s) reset();  // time went back: start again
  samples_[head_] = Sample{t_s, position};
  head_ = (head_ + 1) % kCapacity;
  if (count_ < kCapacity) ++count_;
}

std::size_t MocapVelocity::in_window() const {
  std::size_t n = 0;
  while (n < count_ && at(0).t_s - at(n).t_s <= window_s_) ++n;
  return n;
}

bool MocapVelocity::valid(double now_s, double max_age_s) const {
  const std::size_t n = in_window();
  return n >= 3 && at(0).t_s - at(n - 1).t_s >= 0.5 * window_s_ &&
         now_s - at(0).t_s <= max_age_s;
}

Eigen::Vector3d MocapVelocity::velocity() const {
  const std::size_t n = in_window();
  if (n < 2) return Eigen::Vector3d::Zero();
  // Slope of p against t, relative to the newest sample (well conditioned).
  double st = 0, stt = 0;
  Eigen::Vector3d sp = Eigen::Vector3d::Zero(), stp = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const double t = at(i).t_s - at(0).t_s;
    st += t;
    stt += t * t;
    sp += at(i).p;
    stp += t * at(i).p;
  }
  const double k = static_cast<double>(n);
  const double d = k * stt - st * st;
  if (!(d > 0)) return Eigen::Vector3d::Zero();
  return (k * stp - st * sp) / d;
}

}  // namespace quadtrack::daemon
