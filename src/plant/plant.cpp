#include "quadtrack/plant/plant.hpp"

#include <algorithm>
#include <cmath>

#include "quadtrack/config/config.hpp"

namespace quadtrack::plant {

PlantSettings PlantSettings::from_config(const config::Config& config, const std::string& prefix) {
  const PlantSettings d;
  PlantSettings s;
  s.rate_hz = config.get_double(prefix + ".rate_hz", d.rate_hz, 10, 100000);
  s.model = model::ModelParameters::from_config(config, prefix + ".model");
  s.input_lag_s = config.get_double(prefix + ".input_lag_s", d.input_lag_s, 0, 10);
  s.actuation_delay_s = config.get_double(prefix + ".actuation_delay_s", d.actuation_delay_s, 0, 2);
  s.position_noise_m = config.get_double(prefix + ".position_noise_m", d.position_noise_m, 0, 1);
  s.yaw_noise_rad = config.get_double(prefix + ".yaw_noise_rad", d.yaw_noise_rad, 0, 1);
  s.noise_seed = static_cast<std::uint64_t>(
      config.get_int(prefix + ".noise_seed", static_cast<int>(d.noise_seed), 0, 1 << 30));
  return s;
}

Plant::Plant(const PlantSettings& settings, const State& initial)
    : settings_(settings), model_(settings.model), state_(initial), rng_(settings.noise_seed) {
  const auto delay_steps =
      static_cast<std::size_t>(std::lround(settings_.actuation_delay_s * settings_.rate_hz));
  delay_line_.assign(delay_steps, Control::Zero());
}

void Plant::reset(const State& initial) {
  state_ = initial;
  applied_.setZero();
  std::fill(delay_line_.begin(), delay_line_.end(), Control::Zero());
  delay_head_ = 0;
  time_ = 0.0;
  pending_dt_ = 0.0;
}

void Plant::step(const Control& u, double dt) {
  if (!(dt > 0.0)) return;
  const Control commanded = u.cwiseMax(-1.0).cwiseMin(1.0);
  const double h = 1.0 / settings_.rate_hz;
  pending_dt_ += dt;
  // Whole substeps at the plant rate, then the remainder, so any dt is exact.
  while (pending_dt_ >= h * (1.0 - 1e-9)) {
    substep(commanded, h);
    pending_dt_ -= h;
  }
  if (pending_dt_ > 1e-12) {
    substep(commanded, pending_dt_);
    pending_dt_ = 0.0;
  }
}

State Plant::derivative(const State& x, const Control& u) const {
  State dx = model_.dynamics(x, u);
  if (wind_x_ != 0.0 || wind_y_ != 0.0) {
    // damping * (v - wind), the wind rotated into the vehicle frame.
    const double c = std::cos(x(model::kPsi)), s = std::sin(x(model::kPsi));
    const double damping = model_.parameters().velocity_damping;
    dx(model::kVx) -= damping * (c * wind_x_ + s * wind_y_);
    dx(model::kVy) -= damping * (-s * wind_x_ + c * wind_y_);
  }
  return dx;
}

void Plant::substep(const Control& commanded, double h) {
  Control delayed = commanded;
  if (!delay_line_.empty()) {
    delayed = delay_line_[delay_head_];
    delay_line_[delay_head_] = commanded;
    delay_head_ = (delay_head_ + 1) % delay_line_.size();
  }
  if (settings_.input_lag_s > 0.0) {
    // Exact discretisation of du/dt = (u_cmd - u) / tau over h.
    const double a = std::exp(-h / settings_.input_lag_s);
    applied_ = a * applied_ + (1.0 - a) * delayed;
  } else {
    applied_ = delayed;
  }
  const State k1 = derivative(state_, applied_);
  const State k2 = derivative(state_ + 0.5 * h * k1, applied_);
  const State k3 = derivative(state_ + 0.5 * h * k2, applied_);
  const State k4 = derivative(state_ + h * k3, applied_);
  state_ += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  time_ += h;
}

Pose Plant::measure_pose() {
  Pose pose{state_(model::kX), state_(model::kY), state_(model::kZ), state_(model::kPsi)};
  if (settings_.position_noise_m > 0.0) {
    pose.x += settings_.position_noise_m * normal_(rng_);
    pose.y += settings_.position_noise_m * normal_(rng_);
    pose.z += settings_.position_noise_m * normal_(rng_);
  }
  if (settings_.yaw_noise_rad > 0.0) pose.psi += settings_.yaw_noise_rad * normal_(rng_);
  return pose;
}

}  // namespace quadtrack::plant
