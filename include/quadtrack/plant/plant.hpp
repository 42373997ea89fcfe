// The paper plant (`plant.type: paper`): the model of eq. (3) integrated with
// RK4, plus the mismatch knobs (velocity gain scale, a first-order lag on the
// inputs, an actuation delay) and mocap noise. It is the controller's own
// prediction model; attitude_plant.hpp is the one that is not.
#pragma once

#include "quadtrack/plant/actuation.hpp"
#include "quadtrack/plant/sensors.hpp"
#include "quadtrack/plant/vehicle_plant.hpp"

namespace quadtrack::plant {

class Plant final : public VehiclePlant {
 public:
  explicit Plant(const PlantSettings& settings, const State& initial = State::Zero());

  void reset(const State& initial) override;
  void step(const Control& u, double dt) override;
  // Brakes the vehicle-frame velocity at hover_brake_per_s (through the delay, as a PCMD).
  void hover(double dt) override;
  // Scales the gains by (limit / identified_limits), as the drone's CONFIG does.
  void set_limits(const PlantLimits& limits) override;
  // The velocity damping of eq. (3) acts on the velocity relative to the air,
  // so an uncommanded vehicle drifts with the wind.
  void set_wind(double x_m_s, double y_m_s) override {
    wind_x_ = x_m_s;
    wind_y_ = y_m_s;
  }

  const State& state() const override { return state_; }
  void set_state(const State& state) override { state_ = state; }
  const Control& applied_input() const override { return actuation_.acting().u; }
  double time() const override { return time_; }
  Pose measure_pose() override;
  // Tilt as the applied input times euler_angle_max; true velocities and yaw.
  NavdataReading measure_navdata() override;
  const PlantSettings& settings() const override { return settings_; }
  // The coefficients flown now (after the gain scale and the limits).
  const model::ModelParameters& parameters() const { return model_.parameters(); }

 private:
  void substep(const Control& commanded, double h);
  State derivative(const State& x, const Control& u) const;

  PlantSettings settings_;
  PlantLimits limits_;
  model::QuadrotorModel model_;
  State state_;
  Actuation actuation_;
  Sensors sensors_;
  double time_ = 0.0;
  double pending_dt_ = 0.0;             // time not yet integrated (dt not a multiple of 1/rate)
  double wind_x_ = 0.0, wind_y_ = 0.0;  // m/s, world frame
};

}  // namespace quadtrack::plant
