#include "quadtrack/control/preview.hpp"

#include <algorithm>

#include "quadtrack/estimation/angle.hpp"

namespace quadtrack::control {

MissionPreview::MissionPreview(int steps) : steps_(std::max(steps, 1)), targets_(steps_ + 1) {}

const StageTargets& MissionPreview::sample(const Reference& mission, const PreviewInput& in) {
  targets_.count = steps_ + 1;
  targets_.dtau = std::max(in.horizon_s, 0.0) / steps_;
  const ReferenceSample now = mission.sample(in.mission_t);
  for (int j = 0; j <= steps_; ++j) {
    const double tau = j * targets_.dtau;
    const ReferenceSample ahead = j == 0 ? now : mission.sample(in.mission_t + tau);
    model::State& x_des = targets_.x_des[static_cast<std::size_t>(j)];
    model::Control& u_ref = targets_.u_ref[static_cast<std::size_t>(j)];
    x_des.setZero();
    u_ref.setZero();
    x_des.head<4>() = ahead.w + in.shift;
    // Yaw: on the branch of this tick's target, turning as the mission turns.
    const double turn = estimation::wrap_angle(ahead.w(3) - now.w(3));
    x_des(3) = in.x_des(3) + turn;
    apply_feedforward(in.feedforward, ahead.w_dot, in.psi_rad + turn, in.model, x_des, u_ref);
  }
  return targets_;
}

}  // namespace quadtrack::control
