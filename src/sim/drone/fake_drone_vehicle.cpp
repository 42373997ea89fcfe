#include "quadtrack/sim/drone/fake_drone_vehicle.hpp"

#include <algorithm>

namespace quadtrack::sim {
namespace {

constexpr double kGravity = 9.81;  // m/s^2, an emergency (motors cut) is a free fall

// The plant, told how hard the drone's hover brakes and at which limits the
// paper plant's model was identified (a PCMD scales with the CONFIG limits).
plant::PlantSettings vehicle_plant(const FakeVehicleSettings& s) {
  plant::PlantSettings p = s.plant;
  p.hover_brake_per_s = s.hover_brake_per_s;
  p.identified_limits = {s.model_euler_angle_max, s.model_control_vz_max, s.model_control_yaw};
  return p;
}

plant::PlantLimits plant_limits(const FakeDroneLimits& l) {
  return {l.euler_angle_max, l.control_vz_max, l.control_yaw};
}

}  // namespace

const char* to_string(VehicleMode mode) {
  switch (mode) {
    case VehicleMode::kLanded:
      return "landed";
    case VehicleMode::kTakingOff:
      return "taking_off";
    case VehicleMode::kHovering:
      return "hovering";
    case VehicleMode::kFlying:
      return "flying";
    case VehicleMode::kLanding:
      return "landing";
    case VehicleMode::kEmergency:
      return "emergency";
  }
  return "unknown";
}

FakeVehicle::FakeVehicle(const FakeVehicleSettings& settings)
    : settings_(settings), plant_(plant::make_plant(vehicle_plant(settings))) {
  plant_->set_limits(plant_limits(limits_));
  truth_.battery_pct = settings_.battery_pct;
  truth_.low_battery = truth_.battery_pct < settings_.battery_low_pct;
}

bool FakeVehicle::airborne() const {
  const VehicleMode m = truth_.mode;
  return m == VehicleMode::kTakingOff || m == VehicleMode::kHovering || m == VehicleMode::kFlying ||
         m == VehicleMode::kLanding;
}

void FakeVehicle::set_limits(const FakeDroneLimits& limits) {
  limits_ = limits;
  plant_->set_limits(plant_limits(limits_));
  clamp_altitude();
}

void FakeVehicle::sag_battery(double pct) {
  truth_.battery_pct = std::max(0.0, truth_.battery_pct - pct);
  truth_.low_battery = truth_.battery_pct < settings_.battery_low_pct;
}

void FakeVehicle::set_down() {
  model::State x = plant_->state();
  x(model::kZ) = 0.0;
  x(model::kVx) = x(model::kVy) = 0.0;
  plant_->set_state(x);
  truth_.state = x;
  truth_.mode = VehicleMode::kLanded;
  mode_time_s_ = 0.0;
  fall_speed_ = 0.0;
}

void FakeVehicle::toggle_emergency() {
  if (truth_.mode != VehicleMode::kEmergency) {
    truth_.mode = VehicleMode::kEmergency;  // motors cut wherever it is
    mode_time_s_ = 0.0;
    fall_speed_ = 0.0;
  } else if (plant_->state()(model::kZ) <= 0.0) {
    truth_.mode = VehicleMode::kLanded;  // cleared only once it lies on the ground
    mode_time_s_ = 0.0;
  }
}

void FakeVehicle::clamp_altitude() {
  model::State x = plant_->state();
  const double z = std::clamp(x(model::kZ), 0.0, limits_.altitude_max);
  if (z != x(model::kZ)) {
    x(model::kZ) = z;
    plant_->set_state(x);
  }
}

void FakeVehicle::fly(const VehicleInput& input, double dt) {
  truth_.mode = input.progressive ? VehicleMode::kFlying : VehicleMode::kHovering;
  if (input.progressive) {
    plant_->step(input.u, dt);
  } else {
    plant_->hover(dt);  // the drone's own position hold
  }
  clamp_altitude();  // the ground and control:altitude_max stop it
}

void FakeVehicle::step(const VehicleInput& input, double dt) {
  if (!(dt > 0.0)) return;
  const VehicleMode before = truth_.mode;
  const double z_before = plant_->state()(model::kZ);
  truth_.low_battery = truth_.battery_pct < settings_.battery_low_pct;
  const bool may_fly = input.takeoff && !truth_.low_battery;

  switch (truth_.mode) {
    case VehicleMode::kLanded: {
      model::State x = plant_->state();
      x(model::kZ) = 0.0;
      x(model::kVx) = x(model::kVy) = 0.0;
      plant_->set_state(x);
      if (may_fly) truth_.mode = VehicleMode::kTakingOff;
      break;
    }
    case VehicleMode::kTakingOff: {
      if (!may_fly) {
        truth_.mode = VehicleMode::kLanding;
        break;
      }
      plant_->hover(dt);
      model::State x = plant_->state();
      const double rate = settings_.takeoff_altitude_m / settings_.takeoff_s;
      x(model::kZ) = std::min(settings_.takeoff_altitude_m, z_before + rate * dt);
      plant_->set_state(x);
      clamp_altitude();
      if (mode_time_s_ + dt >= settings_.takeoff_s) truth_.mode = VehicleMode::kHovering;
      break;
    }
    case VehicleMode::kHovering:
    case VehicleMode::kFlying:
      if (!may_fly) {
        truth_.mode = VehicleMode::kLanding;
      } else {
        fly(input, dt);
      }
      break;
    case VehicleMode::kLanding: {
      if (may_fly) {  // take-off bit set again: stop the descent and hold
        fly(VehicleInput{true, false, model::Control::Zero()}, dt);
        break;
      }
      plant_->hover(dt);
      model::State x = plant_->state();
      x(model::kZ) = z_before - settings_.landing_speed_m_s * dt;
      if (x(model::kZ) <= 0.0) {
        x(model::kZ) = 0.0;
        x(model::kVx) = x(model::kVy) = 0.0;
        truth_.mode = VehicleMode::kLanded;
      }
      plant_->set_state(x);
      break;
    }
    case VehicleMode::kEmergency: {
      model::State x = plant_->state();
      if (x(model::kZ) > 0.0) {
        plant_->step(model::Control::Zero(), dt);  // no thrust: only drag acts
        x = plant_->state();
        fall_speed_ += kGravity * dt;
        x(model::kZ) = std::max(0.0, z_before - fall_speed_ * dt);
      }
      if (x(model::kZ) <= 0.0) {
        x(model::kVx) = x(model::kVy) = 0.0;
        fall_speed_ = 0.0;
      }
      plant_->set_state(x);
      break;
    }
  }

  if (airborne()) {
    truth_.battery_pct =
        std::max(0.0, truth_.battery_pct - settings_.battery_drain_pct_per_min / 60.0 * dt);
  }
  mode_time_s_ = truth_.mode == before ? mode_time_s_ + dt : 0.0;
  truth_.time_s += dt;
  truth_.state = plant_->state();
  truth_.applied = plant_->applied_input();
  truth_.navdata = plant_->measure_navdata();
  truth_.climb_rate = (truth_.state(model::kZ) - z_before) / dt;
}

}  // namespace quadtrack::sim
