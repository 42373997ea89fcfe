#include "quadtrack/control/mismatch_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::control {
namespace {

constexpr double kMaxGapS = 0.2;    // a longer gap between ticks breaks the chain of blocks
constexpr double kMinCount = 8.0;   // comparisons (two per block pair) before a ratio counts
// The ratio counts once its standard error is below this fraction of it (of 1
// below 1): unmodelled delay scatters the residual (2.2x the gain behind 0.2 s
// of delay and lag: 1.9 +- 0.19 through the daemon's link).
constexpr double kMaxRelativeStderr = 0.2;

}  // namespace

void MismatchMonitor::reset() {
  restart_chain();
  sxy_ = sxx_ = syy_ = count_ = 0;
  off_ = has_warned_ = false;
  off_since_ = last_warn_t_ = 0;
}

void MismatchMonitor::restart_chain() {
  has_block_ = has_previous_ = false;
  last_u_.setZero();
}

void MismatchMonitor::close_block(const estimation::PoseMeasurement& pose) {
  const Eigen::Vector2d p2(pose.x, pose.y);
  if (has_previous_) {
    const Block& a = previous_;
    const Block& b = block_;
    const double ba = a.t_end - a.t_start, bb = b.t_end - b.t_start;
    // The triangle-weighted eq. (3) (see the header), world frame, then turned
    // into the vehicle frame at T1 (yaw changes little over two blocks).
    const Eigen::Vector2d dv = (p2 - b.p_start) / bb - (b.p_start - a.p_start) / ba;
    const Eigen::Vector2d iv = b.p_sum / bb - a.p_sum / ba;
    const double c = std::cos(b.yaw_start), s = std::sin(b.yaw_start);
    const Eigen::Vector2d dv_v(c * dv(0) + s * dv(1), -s * dv(0) + c * dv(1));
    const Eigen::Vector2d iv_v(c * iv(0) + s * iv(1), -s * iv(0) + c * iv(1));
    const Eigen::Vector2d u = a.s1 / ba + (bb * b.s0 - b.s1) / bb;
    const Eigen::Vector2d y = dv_v - model_.velocity_damping * iv_v;
    const Eigen::Vector2d x = model_.velocity_gain * u;
    const double forget = std::exp(-bb / s_.window_s);
    sxy_ = forget * sxy_ + x.dot(y);
    sxx_ = forget * sxx_ + x.squaredNorm();
    syy_ = forget * syy_ + y.squaredNorm();
    count_ = forget * count_ + 2.0;
  }
  previous_ = block_;
  has_previous_ = true;
}

void MismatchMonitor::update(const MismatchInput& in, MismatchStatus& st) {
  st = MismatchStatus{};
  if (!s_.enabled || !std::isfinite(in.t_s)) return;
  const double t = in.t_s;
  const bool pose_ok = in.has_pose && std::isfinite(in.pose.x) && std::isfinite(in.pose.y) &&
                       std::isfinite(in.pose.psi);
  const bool u_ok = in.u.allFinite();
  if (!in.active || !u_ok) {
    restart_chain();  // a hover tick is the drone's own hover, not eq. (3)
  } else {
    if (has_block_) {
      const double dt = t - last_t_;
      if (!(dt > 0.0) || dt > kMaxGapS) {
        restart_chain();
      } else {
        const double mid = 0.5 * (last_t_ + t) - block_.t_start;
        const Eigen::Vector2d u = last_u_.head<2>();
        block_.s0 += u * dt;
        block_.s1 += u * (dt * mid);
        const Eigen::Vector2d p = pose_ok ? Eigen::Vector2d(in.pose.x, in.pose.y) : last_p_;
        block_.p_sum += 0.5 * (last_p_ + p) * dt;
      }
    }
    if (pose_ok) last_p_ = Eigen::Vector2d(in.pose.x, in.pose.y);
    const bool full = has_block_ && t - block_.t_start >= s_.block_s - 1e-9;
    if (pose_ok && (!has_block_ || full)) {
      if (full) {
        block_.t_end = t;
        close_block(in.pose);
      }
      block_ = Block{};
      block_.t_start = t;
      block_.p_start = last_p_;
      block_.yaw_start = in.pose.psi;
      has_block_ = true;
    }
    last_t_ = t;
    last_u_ = in.u;
  }

  // Judged only while flying, once enough excitation has been seen (sxx, the
  // model's velocity changes squared) for a ratio known to 20 % (the
  // residual's scatter over sxx). In flight without excitation (a hover on
  // the spot) both decay alike: the verdict stands until new evidence.
  st.valid = false;
  if (in.active && count_ >= kMinCount &&
      sxx_ >= s_.min_excitation_mps * s_.min_excitation_mps * kMinCount) {
    const double ratio = sxy_ / sxx_;
    const double residual = std::max(syy_ - ratio * sxy_, 0.0) / std::max(count_ - 1.0, 1.0);
    st.valid = std::sqrt(residual / sxx_) <= kMaxRelativeStderr * std::max(ratio, 1.0);
  }
  if (!st.valid) {
    off_ = false;
    return;
  }
  st.gain_ratio = sxy_ / sxx_;
  st.off = st.gain_ratio > s_.ratio_limit || st.gain_ratio < 1.0 / s_.ratio_limit;
  if (!st.off) {
    off_ = false;
    return;
  }
  if (!off_) {
    off_ = true;
    off_since_ = t;
  }
  st.off_s = t - off_since_;
  // Off for hold_s: warn; still off, remind at most every repeat_s.
  if (st.off_s >= s_.hold_s - 1e-9 && (!has_warned_ || t - last_warn_t_ >= s_.repeat_s - 1e-9)) {
    st.warn = true;
    has_warned_ = true;
    last_warn_t_ = t;
  }
}

}  // namespace quadtrack::control
