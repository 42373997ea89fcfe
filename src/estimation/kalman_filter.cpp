#include "quadtrack/estimation/kalman_filter.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "quadtrack/estimation/angle.hpp"

namespace quadtrack::estimation {

using namespace model;

void predict(const QuadrotorModel& model, const CommandHistory& commands, double delay_s,
             double t0_s, double t1_s, State& x, Covariance* p, const Covariance* q_density) {
  constexpr double kMaxStep = 0.005;  // s; Euler error well below mocap noise at these speeds
  double t = t0_s;
  while (t < t1_s) {
    const double h = std::min(kMaxStep, t1_s - t);
    const Control u = commands.at(t - delay_s);
    if (p != nullptr) {
      const Covariance f = Covariance::Identity() + model.state_jacobian(x) * h;
      *p = f * *p * f.transpose();
      if (q_density != nullptr) *p += *q_density * h;
    }
    x += model.dynamics(x, u) * h;
    t += h;
  }
}

KalmanFilter::KalmanFilter(const KalmanSettings& settings, const ModelParameters& model)
    : settings_(settings), model_(model) {
  const double qp = settings.position_process_noise;
  const double qv = settings.velocity_process_noise;
  const double qy = settings.yaw_process_noise;
  q_density_.diagonal() << qp * qp, qp * qp, qp * qp, qy * qy, qv * qv, qv * qv;
}

void KalmanFilter::initialize(double t_s, const State& x, double velocity_std_mps) {
  t_ = t_s;
  x_ = x;
  const double sp = settings_.position_noise_m;
  const double sy = settings_.yaw_noise_rad;
  const double sv = velocity_std_mps;
  p_.setZero();
  p_.diagonal() << sp * sp, sp * sp, sp * sp, sy * sy, sv * sv, sv * sv;
  initialized_ = true;
}

void KalmanFilter::predict_to(double t_s, const CommandHistory& commands, double delay_s) {
  if (!(t_s > t_)) return;
  predict(model_, commands, delay_s, t_, t_s, x_, &p_, &q_density_);
  t_ = t_s;
}

void KalmanFilter::correct_pose(double x, double y, double z, double psi) {
  using H = Eigen::Matrix<double, 4, kStateDim>;
  H h = H::Zero();
  h(0, kX) = h(1, kY) = h(2, kZ) = h(3, kPsi) = 1.0;
  Eigen::Vector4d innovation(x - x_(kX), y - x_(kY), z - x_(kZ), wrap_angle(psi - x_(kPsi)));
  const double sp = settings_.position_noise_m;
  const double sy = settings_.yaw_noise_rad;
  const Eigen::Vector4d r(sp * sp, sp * sp, sp * sp, sy * sy);
  const Eigen::Matrix4d s = h * p_ * h.transpose() + Eigen::Matrix4d(r.asDiagonal());
  const Eigen::Matrix<double, kStateDim, 4> k = p_ * h.transpose() * s.inverse();
  x_ += k * innovation;
  p_ = (Covariance::Identity() - k * h) * p_;
  p_ = 0.5 * (p_ + p_.transpose());
}

void KalmanFilter::correct_velocity(double vx_V, double vy_V) {
  using H = Eigen::Matrix<double, 2, kStateDim>;
  H h = H::Zero();
  h(0, kVx) = h(1, kVy) = 1.0;
  const Eigen::Vector2d innovation(vx_V - x_(kVx), vy_V - x_(kVy));
  const double sv = settings_.velocity_noise_mps;
  const Eigen::Matrix2d s = h * p_ * h.transpose() + Eigen::Matrix2d::Identity() * (sv * sv);
  const Eigen::Matrix<double, kStateDim, 2> k = p_ * h.transpose() * s.inverse();
  x_ += k * innovation;
  p_ = (Covariance::Identity() - k * h) * p_;
  p_ = 0.5 * (p_ + p_.transpose());
}

}  // namespace quadtrack::estimation
