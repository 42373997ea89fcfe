// The attitude plant (`plant.type: attitude`): the AR.Drone 2.0 as its own
// attitude loop makes it fly, with the structure and constants Engel, Sturm
// and Cremers identified for tum_ardrone (2012). A PCMD commands a tilt
// (roll/pitch x euler_angle_max), a climb rate and a yaw rate; each follows
// as a first-order lag; the tilted thrust drives the horizontal velocity:
//
//   dtilt/dt = c3 (u euler_angle_max - tilt)
//   dv_W/dt  = c1 (c2 F_W(tilt, psi) - (v_W - wind))
//   dr/dt    = c5 (u_psi control_yaw - r),      dpsi/dt = r
//   dv_z/dt  = c7 (u_z control_vz_max - v_z),   dz/dt = v_z
//
// F_W is the horizontal part of the thrust direction, rotated by yaw. PCMD
// flag 0 is the drone's own velocity hold (it commands the tilt that brakes at
// hover_brake_per_s). Not eq. (3): the controller's model differs in gain,
// damping, the tilt lag and the climb and yaw loops. See docs/controller.md.
#pragma once

#include <Eigen/Core>

#include "quadtrack/plant/actuation.hpp"
#include "quadtrack/plant/sensors.hpp"
#include "quadtrack/plant/vehicle_plant.hpp"

namespace quadtrack::plant {

class AttitudePlant final : public VehiclePlant {
 public:
  // [x, y, z, psi, vx_W, vy_W, v_z, r, tilt_forward, tilt_left]
  using Full = Eigen::Matrix<double, 10, 1>;
  enum Index : int { kX, kY, kZ, kPsi, kVxW, kVyW, kVz, kR, kTiltF, kTiltL };

  explicit AttitudePlant(const PlantSettings& settings, const State& initial = State::Zero());

  void reset(const State& initial) override;
  void step(const Control& u, double dt) override;
  void hover(double dt) override;
  void set_limits(const PlantLimits& limits) override { limits_ = limits; }
  void set_wind(double x_m_s, double y_m_s) override {
    wind_x_ = x_m_s;
    wind_y_ = y_m_s;
  }

  const State& state() const override { return state_; }
  void set_state(const State& state) override;
  const Control& applied_input() const override { return applied_; }
  double time() const override { return time_; }
  Pose measure_pose() override;
  NavdataReading measure_navdata() override;
  const PlantSettings& settings() const override { return settings_; }
  const Full& full_state() const { return full_; }
  const PlantLimits& limits() const { return limits_; }

 private:
  void advance(const Actuated& commanded, double dt);
  void substep(const Actuated& commanded, double h);
  Full derivative(const Full& s, const Actuated& a) const;
  void sync_state();  // state_ from full_
  Pose measure_truth() const;

  PlantSettings settings_;
  PlantLimits limits_;
  Full full_ = Full::Zero();
  State state_ = State::Zero();
  Control applied_ = Control::Zero();
  Actuation actuation_;
  Sensors sensors_;
  double time_ = 0.0;
  double pending_dt_ = 0.0;
  double wind_x_ = 0.0, wind_y_ = 0.0;
};

}  // namespace quadtrack::plant
