// The simulated vehicle: the model of eq. (3) integrated with RK4, plus the
// mismatch a real AR.Drone shows (a first-order lag on the velocity response,
// an actuation delay) and mocap measurement noise. Both the in-process flight
// simulator and the fake drone endpoint fly this one plant.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::plant {

using model::Control;
using model::State;

struct PlantSettings {
  double rate_hz = 500.0;          // RK4 integration rate
  model::ModelParameters model;    // the plant's own coefficients (default: the paper's)
  double input_lag_s = 0.0;        // first-order lag on the applied inputs (0 = none)
  double actuation_delay_s = 0.0;  // pure delay between command and actuation
  double position_noise_m = 0.0;   // std. dev. of mocap position noise
  double yaw_noise_rad = 0.0;      // std. dev. of mocap yaw noise
  std::uint64_t noise_seed = 1;

  // Reads `<prefix>.rate_hz`, `<prefix>.model.*`, ... (prefix "plant").
  static PlantSettings from_config(const config::Config& config, const std::string& prefix);
};

struct Pose {
  double x = 0, y = 0, z = 0, psi = 0;
};

class Plant {
 public:
  explicit Plant(const PlantSettings& settings, const State& initial = State::Zero());

  void reset(const State& initial);
  // Applies `u` (clamped to [-1, 1], as the drone clamps PCMD) for `dt` seconds.
  void step(const Control& u, double dt);

  const State& state() const { return state_; }
  // The inputs currently acting on the vehicle (after delay and lag).
  const Control& applied_input() const { return applied_; }
  double time() const { return time_; }
  // What the motion-capture system would report now (noisy position and yaw).
  Pose measure_pose();
  // Sets the true state directly (the ground or an altitude limit stops the vehicle).
  void set_state(const State& state) { state_ = state; }
  // Wind: the air moves at (x, y) m/s in the world frame. The velocity damping
  // of eq. (3) acts on the velocity relative to the air, so an uncommanded
  // vehicle drifts with the wind.
  void set_wind(double x_m_s, double y_m_s) {
    wind_x_ = x_m_s;
    wind_y_ = y_m_s;
  }

  const PlantSettings& settings() const { return settings_; }

 private:
  void substep(const Control& commanded, double h);
  State derivative(const State& x, const Control& u) const;

  PlantSettings settings_;
  model::QuadrotorModel model_;
  State state_;
  Control applied_ = Control::Zero();
  std::vector<Control> delay_line_;  // ring buffer, sized at construction
  std::size_t delay_head_ = 0;
  double time_ = 0.0;
  double pending_dt_ = 0.0;             // time not yet integrated (dt not a multiple of 1/rate)
  double wind_x_ = 0.0, wind_y_ = 0.0;  // m/s, world frame
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace quadtrack::plant
