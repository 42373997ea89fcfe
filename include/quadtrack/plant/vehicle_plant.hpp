// The simulated vehicle as the simulators see it: commands in (a progressive
// PCMD, or flag 0: the drone's own hover), the true state and what the sensors
// report out. Two plants implement it (plant_settings.hpp, `plant.type`): the
// paper's eq. (3) (plant.hpp) and the AR.Drone's attitude loop
// (attitude_plant.hpp). The in-process flight simulator and the fake drone fly
// whichever make_plant builds.
#pragma once

#include <memory>

#include "quadtrack/model/quadrotor_model.hpp"
#include "quadtrack/plant/plant_settings.hpp"
#include "quadtrack/plant/sensors.hpp"

namespace quadtrack::plant {

using model::Control;
using model::State;

class VehiclePlant {
 public:
  virtual ~VehiclePlant() = default;

  // Back to `initial` at rest (tilt, rates, delay line and lag cleared), time 0.
  virtual void reset(const State& initial) = 0;
  // A progressive PCMD `u` (controller frame, clamped to [-1, 1]) for `dt` seconds.
  virtual void step(const Control& u, double dt) = 0;
  // PCMD flag 0 for `dt` seconds: the drone holds position by itself.
  virtual void hover(double dt) = 0;
  // The flight limits the session sent (CONFIG); keeps the state.
  virtual void set_limits(const PlantLimits& limits) = 0;
  // Wind: the air moves at (x, y) m/s in the world frame.
  virtual void set_wind(double x_m_s, double y_m_s) = 0;

  // [x, y, z, psi, vx_V, vy_V]: world position and yaw, vehicle-frame velocity.
  virtual const State& state() const = 0;
  // Sets position, yaw and horizontal velocity (the ground or an altitude limit stops it).
  virtual void set_state(const State& state) = 0;
  // The normalised inputs acting now (after delay and lag; hover: the brake).
  virtual const Control& applied_input() const = 0;
  virtual double time() const = 0;
  // What the motion-capture system reports now (noisy, and late on the attitude plant).
  virtual Pose measure_pose() = 0;
  // What navdata reports now: tilt, yaw, body velocities (noisy on the attitude plant).
  virtual NavdataReading measure_navdata() = 0;

  virtual const PlantSettings& settings() const = 0;
};

// The plant `settings.type` names, at `initial`.
std::unique_ptr<VehiclePlant> make_plant(const PlantSettings& settings,
                                         const State& initial = State::Zero());

}  // namespace quadtrack::plant
