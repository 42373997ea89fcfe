// An extended Kalman filter on the paper's model, eq. (3): the state
// [x, y, z, psi, vx_V, vy_V] is predicted with the commands sent (the model's
// input) and corrected by mocap poses (x, y, z, psi) and, where given, the
// drone's vehicle-frame velocities. Velocity is thus estimated from the model
// and all poses together instead of from differences of two noisy ones.
// Fixed-size matrices only: nothing allocates.
#pragma once

#include "quadtrack/estimation/command_history.hpp"
#include "quadtrack/estimation/estimator_schema.hpp"
#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::estimation {

struct KalmanSettings {
  // Measurement noise (standard deviations).
  double position_noise_m = kEstimatorSchema.number("kalman.position_noise_m");  // mocap position
  double yaw_noise_rad = kEstimatorSchema.number("kalman.yaw_noise_rad");        // mocap yaw
  // navdata velocity
  double velocity_noise_mps = kEstimatorSchema.number("kalman.velocity_noise_mps");
  // Process noise (white-noise densities): what eq. (3) does not model.
  // m/s/sqrt(Hz) on x, y, z (unmodelled velocity)
  double position_process_noise = kEstimatorSchema.number("kalman.position_process_noise");
  // rad/s/sqrt(Hz) on psi
  double yaw_process_noise = kEstimatorSchema.number("kalman.yaw_process_noise");
  // m/s^2/sqrt(Hz) on vx_V, vy_V (unmodelled force)
  double velocity_process_noise = kEstimatorSchema.number("kalman.velocity_process_noise");
  // velocity uncertainty at the first pose
  double initial_velocity_std_mps = kEstimatorSchema.number("kalman.initial_velocity_std_mps");
};

using Covariance = Eigen::Matrix<double, model::kStateDim, model::kStateDim>;

// Integrates eq. (3) from t0_s to t1_s with the commands in `commands` as the
// vehicle saw them (sent `delay_s` earlier), in steps of at most 5 ms. With a
// covariance, also propagates it: P <- F P F' + Q h per step.
void predict(const model::QuadrotorModel& model, const CommandHistory& commands, double delay_s,
             double t0_s, double t1_s, model::State& x, Covariance* p = nullptr,
             const Covariance* q_density = nullptr);

class KalmanFilter {
 public:
  KalmanFilter(const KalmanSettings& settings, const model::ModelParameters& model);

  // Starts at a pose: position and yaw measured, velocity `v_V` with its std.
  void initialize(double t_s, const model::State& x, double velocity_std_mps);
  // Predicts to t_s (no-op if t_s is not after the filter's time).
  void predict_to(double t_s, const CommandHistory& commands, double delay_s);
  // Corrections at the filter's time; psi may be on any branch.
  void correct_pose(double x, double y, double z, double psi);
  void correct_velocity(double vx_V, double vy_V);

  bool initialized() const { return initialized_; }
  bool finite() const { return x_.allFinite() && p_.allFinite(); }
  double time() const { return t_; }
  const model::State& state() const { return x_; }
  const Covariance& covariance() const { return p_; }
  const model::QuadrotorModel& model() const { return model_; }
  void reset() { initialized_ = false; }

 private:
  KalmanSettings settings_;
  model::QuadrotorModel model_;
  Covariance q_density_ = Covariance::Zero();
  bool initialized_ = false;
  double t_ = 0;
  model::State x_ = model::State::Zero();
  Covariance p_ = Covariance::Identity();
};

}  // namespace quadtrack::estimation
