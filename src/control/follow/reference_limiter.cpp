#include "quadtrack/control/follow/reference_limiter.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::control {

namespace {
// v scaled down to norm at most `limit`; true if it was.
bool clamp_norm(Eigen::Vector3d& v, double limit) {
  const double n = v.norm();
  if (!(n > limit)) return false;
  v *= limit / n;
  return true;
}
}  // namespace

void ReferenceLimiter::reset(const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  p_ = p;
  v_ = v;
  clamp_norm(v_, settings_.max_speed_mps);
}

LimiterStep ReferenceLimiter::step(const Eigen::Vector3d& p_des, const Eigen::Vector3d& v_des,
                                   double dt, const FenceBox* box) {
  LimiterStep r;
  if (!(dt > 0)) return r;
  const double a = settings_.max_accel_mps2;
  // The speed that can still stop within d (a little under the bound, since
  // the commanded velocity is reached a step late).
  const auto stoppable = [a](double d) { return std::sqrt(1.8 * a * std::max(d, 0.0)); };
  // The gap that remains after moving along with the desired point over dt
  // (p_des is where it is at the end of this step).
  const Eigen::Vector3d e = p_des - p_ - v_des * dt;
  const double d = e.norm();
  Eigen::Vector3d v_cmd = v_des;
  if (d > 1e-12) {
    const double closing = std::min(settings_.gain_per_s * d, stoppable(d));
    v_cmd += e * (closing / d);
  }
  if (box != nullptr && box->enabled) {
    for (int i = 0; i < 3; ++i)
      v_cmd(i) =
          std::clamp(v_cmd(i), -stoppable(p_(i) - box->min(i)), stoppable(box->max(i) - p_(i)));
  }
  r.speed_limited = clamp_norm(v_cmd, settings_.max_speed_mps);
  Eigen::Vector3d dv = v_cmd - v_;
  r.accel_limited = clamp_norm(dv, a * dt);
  const Eigen::Vector3d v0 = v_;
  v_ += dv;
  p_ += 0.5 * (v0 + v_) * dt;  // the exact path under the constant acceleration dv / dt
  return r;
}

}  // namespace quadtrack::control
