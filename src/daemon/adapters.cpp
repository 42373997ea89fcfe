#include "quadtrack/daemon/adapters.hpp"

namespace quadtrack::daemon {

estimation::PoseMeasurement pose_measurement(const mocap::TrackedPose& pose, TimePoint origin) {
  estimation::PoseMeasurement m;
  m.t_s = seconds_since(origin, pose.receive_time);
  m.x = pose.position[0];
  m.y = pose.position[1];
  m.z = pose.position[2];
  m.psi = pose.yaw;
  return m;
}

control::TargetObservation target_observation(const mocap::TrackedPose& pose, TimePoint origin) {
  control::TargetObservation o;
  o.t_s = seconds_since(origin, pose.receive_time);
  o.pose << pose.position[0], pose.position[1], pose.position[2], pose.yaw;
  return o;
}

estimation::VelocityMeasurement velocity_measurement(const ardrone::NavdataDemo& demo,
                                                     TimePoint received, TimePoint origin) {
  estimation::VelocityMeasurement v;
  v.t_s = seconds_since(origin, received);
  v.vx_V = demo.vx_m_s();
  v.vy_V = -demo.vy_m_s();
  return v;
}

DroneState drone_state(bool has_navdata, const ardrone::Navdata& navdata) {
  if (!has_navdata) return DroneState::kUnknown;
  if (ardrone::state_bits::has(navdata.state, ardrone::state_bits::kEmergency))
    return DroneState::kEmergency;
  if (!navdata.has_demo) return DroneState::kUnknown;
  using ardrone::CtrlState;
  switch (static_cast<CtrlState>(navdata.demo.major())) {
    case CtrlState::kLanded:
    case CtrlState::kDefault:
    case CtrlState::kInit:
      return DroneState::kLanded;
    case CtrlState::kTakingOff:
      return DroneState::kTakingOff;
    case CtrlState::kFlying:
    case CtrlState::kHovering:
    case CtrlState::kGotoFix:
    case CtrlState::kLooping:
      return DroneState::kFlying;
    case CtrlState::kLanding:
      return DroneState::kLanding;
    case CtrlState::kTest:
      return DroneState::kUnknown;
  }
  return DroneState::kUnknown;
}

ardrone::SessionCommand session_command(const control::ControllerOutput& control,
                                        const SupervisorOutput& supervisor) {
  ardrone::SessionCommand command;  // hover
  const bool may_fly =
      supervisor.demand == ControlDemand::kHold || supervisor.demand == ControlDemand::kMission;
  const bool has_command = control.result == control::ControlResult::kOk &&
                           (control.mode == control::ControlMode::kMission ||
                            control.mode == control::ControlMode::kHold) &&
                           control.u.allFinite();
  if (may_fly && has_command) {
    command.hover = false;
    command.u = control.u;
  }
  return command;
}

ControllerVerdict controller_verdict(const control::ControllerOutput& control) {
  switch (control.result) {
    case control::ControlResult::kOk:
    case control::ControlResult::kIdle:
      return ControllerVerdict::kOk;
    case control::ControlResult::kEstimateFault:
      return ControllerVerdict::kEstimateFault;
    case control::ControlResult::kSolverFault:
      return ControllerVerdict::kSolverFault;
    case control::ControlResult::kSolverNotConverged:
      return ControllerVerdict::kNotConverged;
  }
  return ControllerVerdict::kSolverFault;
}

}  // namespace quadtrack::daemon
