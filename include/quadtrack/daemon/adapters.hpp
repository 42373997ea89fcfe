// The seams between the I/O components and the control law, one pure function
// each: mocap pose -> estimator pose, navdata -> estimator velocity and drone
// state, controller + supervisor -> the session's command. Time crosses every
// seam the same way: seconds on quadtrack::Clock since one origin (the flight
// loop's: its first pose, in the daemon and in a replay alike).
#pragma once

#include "quadtrack/ardrone/navdata.hpp"
#include "quadtrack/ardrone/session/session_core.hpp"
#include "quadtrack/common/clock.hpp"
#include "quadtrack/control/controller.hpp"
#include "quadtrack/daemon/supervisor.hpp"
#include "quadtrack/estimation/state_estimator.hpp"
#include "quadtrack/mocap/tracked_pose.hpp"

namespace quadtrack::daemon {

// A world-frame mocap pose (already converted by the VRPN client) at the
// time it was received, in seconds since `origin`.
estimation::PoseMeasurement pose_measurement(const mocap::TrackedPose& pose, TimePoint origin);

// A follow mission's target: the world-frame pose of an extra tracker, at
// the time it was received, in seconds since `origin`.
control::TargetObservation target_observation(const mocap::TrackedPose& pose, TimePoint origin);

// The drone's vehicle-frame velocity from the navdata demo block, received at
// `received`. Navdata reports mm/s with vy > 0 to the RIGHT (ardrone.md §5.5,
// the fake drone's convention); the controller's v_V has vy > 0 to the left.
estimation::VelocityMeasurement velocity_measurement(const ardrone::NavdataDemo& demo,
                                                     TimePoint received, TimePoint origin);

// What the drone says it is doing: the emergency bit first, then the demo
// block's ctrl_state (flying covers flying, hovering, goto-fix and looping).
// kUnknown without a decoded demo block.
DroneState drone_state(bool has_navdata, const ardrone::Navdata& navdata);

// The command for the session: the controller's u only while the supervisor
// lets it fly (hold or mission) and the controller produced a command (no
// fault, finite); otherwise hover (PCMD flag 0). The PCMD signs are applied
// by the session (ardrone/pcmd_mapping).
ardrone::SessionCommand session_command(const control::ControllerOutput& control,
                                        const SupervisorOutput& supervisor);

// The controller's verdict for the supervisor.
ControllerVerdict controller_verdict(const control::ControllerOutput& control);

}  // namespace quadtrack::daemon
