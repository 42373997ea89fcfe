#include "quadtrack/daemon/supervisor.hpp"

#include <cmath>

namespace quadtrack::daemon {

const char* to_string(SupervisorState state) {
  switch (state) {
    case SupervisorState::kInit:
      return "init";
    case SupervisorState::kLanded:
      return "landed";
    case SupervisorState::kTakingOff:
      return "taking_off";
    case SupervisorState::kFlying:
      return "flying";
    case SupervisorState::kLanding:
      return "landing";
    case SupervisorState::kEmergency:
      return "emergency";
    case SupervisorState::kFailsafe:
      return "failsafe";
  }
  return "?";
}

const char* to_string(DroneState state) {
  switch (state) {
    case DroneState::kUnknown:
      return "unknown";
    case DroneState::kLanded:
      return "landed";
    case DroneState::kTakingOff:
      return "taking_off";
    case DroneState::kFlying:
      return "flying";
    case DroneState::kLanding:
      return "landing";
    case DroneState::kEmergency:
      return "emergency";
  }
  return "?";
}

const char* to_string(SupervisorRequest request) {
  switch (request) {
    case SupervisorRequest::kNone:
      return "none";
    case SupervisorRequest::kTakeoff:
      return "takeoff";
    case SupervisorRequest::kLand:
      return "land";
    case SupervisorRequest::kHold:
      return "hold";
    case SupervisorRequest::kMission:
      return "mission";
    case SupervisorRequest::kEmergency:
      return "emergency";
    case SupervisorRequest::kReset:
      return "reset";
  }
  return "?";
}

const char* to_string(ControlDemand demand) {
  switch (demand) {
    case ControlDemand::kIdle:
      return "idle";
    case ControlDemand::kHover:
      return "hover";
    case ControlDemand::kHold:
      return "hold";
    case ControlDemand::kMission:
      return "mission";
  }
  return "?";
}

const char* to_string(TransitionReason reason) {
  switch (reason) {
    case TransitionReason::kNone:
      return "none";
    case TransitionReason::kLinkUp:
      return "link_up";
    case TransitionReason::kDroneLanded:
      return "drone_landed";
    case TransitionReason::kDroneAirborne:
      return "drone_airborne";
    case TransitionReason::kDroneEmergency:
      return "drone_emergency";
    case TransitionReason::kDroneLandedUnexpected:
      return "drone_landed_unexpectedly";
    case TransitionReason::kOperatorTakeoff:
      return "operator_takeoff";
    case TransitionReason::kOperatorLand:
      return "operator_land";
    case TransitionReason::kOperatorHold:
      return "operator_hold";
    case TransitionReason::kOperatorMission:
      return "operator_mission";
    case TransitionReason::kOperatorEmergency:
      return "operator_emergency";
    case TransitionReason::kOperatorReset:
      return "operator_reset";
    case TransitionReason::kAutostart:
      return "autostart";
    case TransitionReason::kMissionStarted:
      return "mission_started";
    case TransitionReason::kMissionStartedWide:
      return "mission_started_wide";
    case TransitionReason::kMissionStartTimeout:
      return "mission_start_timeout";
    case TransitionReason::kMissionComplete:
      return "mission_complete";
    case TransitionReason::kTakeoffTimeout:
      return "takeoff_timeout";
    case TransitionReason::kShutdown:
      return "shutdown";
    case TransitionReason::kMocapStale:
      return "mocap_stale";
    case TransitionReason::kNavdataLost:
      return "navdata_lost";
    case TransitionReason::kBatteryLow:
      return "battery_low";
    case TransitionReason::kGeofence:
      return "outside_geofence";
    case TransitionReason::kSolverFault:
      return "solver_fault";
    case TransitionReason::kSolverNotConverged:
      return "solver_not_converged";
    case TransitionReason::kEstimateFault:
      return "estimate_fault";
    case TransitionReason::kRecovered:
      return "recovered";
    case TransitionReason::kDroneNotFlying:
      return "drone_not_flying";
    case TransitionReason::kTargetLost:
      return "target_lost";
    case TransitionReason::kLinkRecovering:
      return "link_recovering";
    case TransitionReason::kConfigNotAcknowledged:
      return "config_not_acknowledged";
    case TransitionReason::kNotFlying:
      return "not_flying";
    case TransitionReason::kNotInEmergency:
      return "not_in_emergency";
    case TransitionReason::kFrameGround:
      return "frame_check_ground";
    case TransitionReason::kFrameProbe:
      return "frame_check_probe";
    case TransitionReason::kFrameMismatch:
      return "frame_mismatch";
  }
  return "?";
}

bool flight_request(SupervisorRequest request) {
  return request == SupervisorRequest::kTakeoff || request == SupervisorRequest::kHold ||
         request == SupervisorRequest::kMission;
}

Supervisor::Supervisor(const SupervisorSettings& settings) : settings_(settings) {}

Supervisor::Health Supervisor::assess(const SupervisorInput& in) const {
  Health h;
  h.mocap = in.has_pose && in.pose_age_s <= settings_.mocap_stale_s;
  h.navdata = in.has_navdata && in.navdata_age_s <= settings_.navdata_stale_s;
  h.battery = !(in.battery_pct < settings_.battery_land_pct);
  // Without a fresh pose the position is unknown: mocap_stale covers that case.
  h.inside = !settings_.geofence.enabled || !h.mocap ||
             settings_.geofence.contains_predicted(in.position, in.has_mocap_velocity,
                                                   in.mocap_velocity);
  h.link = in.link_ready;
  // The airborne fault that decides, most urgent first.
  if (!h.battery) {
    h.fault = TransitionReason::kBatteryLow;
  } else if (!h.inside) {
    h.fault = TransitionReason::kGeofence;
  } else if (in.frame_mismatch) {
    h.fault = TransitionReason::kFrameMismatch;
  } else if (!h.mocap) {
    h.fault = TransitionReason::kMocapStale;
  } else if (!h.navdata) {
    h.fault = TransitionReason::kNavdataLost;
  } else if (!h.link) {
    h.fault = TransitionReason::kLinkRecovering;  // navdata on time, motion not yet
  } else if (in.controller == ControllerVerdict::kSolverFault) {
    h.fault = TransitionReason::kSolverFault;
  } else if (in.controller == ControllerVerdict::kNotConverged) {
    h.fault = TransitionReason::kSolverNotConverged;
  } else if (in.controller == ControllerVerdict::kEstimateFault) {
    h.fault = TransitionReason::kEstimateFault;
  }
  return h;
}

double Supervisor::grace_s(TransitionReason fault) const {
  switch (fault) {
    case TransitionReason::kGeofence:
      return settings_.geofence_grace_s;
    case TransitionReason::kMocapStale:
      return settings_.mocap_grace_s;
    case TransitionReason::kNavdataLost:
    case TransitionReason::kLinkRecovering:  // the same outage, seen later: one grace
      return settings_.navdata_grace_s;
    case TransitionReason::kFrameMismatch:
      return settings_.frame_mismatch_grace_s;
    case TransitionReason::kSolverFault:
    case TransitionReason::kSolverNotConverged:
    case TransitionReason::kEstimateFault:
      return settings_.controller_grace_s;
    default:
      return 0.0;  // battery: land at once
  }
}

void Supervisor::enter(SupervisorState next, TransitionReason reason, const SupervisorInput& in,
                       SupervisorOutput& out) {
  out.transition = true;
  out.from = state_;
  out.reason = reason;
  if (next == SupervisorState::kLanded && flew_) {
    out.flight_ended = true;
    flew_ = false;
  }
  if (next == SupervisorState::kFailsafe && state_ != SupervisorState::kFailsafe) {
    failsafe_since_ = in.now;
    interrupted_running_ = mission_running_;
    interrupted_pending_ = mission_pending_;
  }
  if (next != SupervisorState::kFlying) {
    mission_running_ = false;
    mission_pending_ = false;
  }
  if (state_ == SupervisorState::kInit) init_land_ = false;
  state_ = next;
  state_since_ = in.now;
  approach_timed_ = false;  // a pending mission's approach is timed from its next tick
}

void Supervisor::hold_here(const SupervisorInput& in) {
  hold_target_ = control::Target(in.position[0], in.position[1], in.position[2], in.yaw_rad);
}

void Supervisor::refuse(TransitionReason why, SupervisorOutput& out) {
  out.request_refused = true;
  out.refused_because = why;
}

TransitionReason Supervisor::link_blocks(const SupervisorInput& in) const {
  if (!in.has_navdata) return TransitionReason::kNavdataLost;
  if (in.config_failed) return TransitionReason::kConfigNotAcknowledged;
  if (!in.link_ready) return TransitionReason::kLinkRecovering;
  return TransitionReason::kNone;
}

void Supervisor::begin_landing(TransitionReason reason, const SupervisorInput& in,
                               SupervisorOutput& out) {
  out.flight_request = ardrone::FlightRequest::kLand;
  last_land_request_ = in.now;
  enter(SupervisorState::kLanding, reason, in, out);
}

SupervisorResult Supervisor::update(const SupervisorInput& in, SupervisorOutput& out) {
  out = SupervisorOutput{};
  const Health h = assess(in);

  // Emergency pre-empts everything: the operator's, or the drone's own.
  if (in.request == SupervisorRequest::kEmergency && state_ != SupervisorState::kEmergency) {
    out.flight_request = ardrone::FlightRequest::kEmergency;
    reset_pending_ = false;
    enter(SupervisorState::kEmergency, TransitionReason::kOperatorEmergency, in, out);
  } else if (in.drone == DroneState::kEmergency && state_ != SupervisorState::kEmergency) {
    reset_pending_ = false;
    enter(SupervisorState::kEmergency, TransitionReason::kDroneEmergency, in, out);
  } else {
    if (in.request == SupervisorRequest::kReset && state_ != SupervisorState::kEmergency)
      refuse(TransitionReason::kNotInEmergency, out);
    switch (state_) {
      case SupervisorState::kInit:
        if (in.link_ready && in.has_navdata) {
          if (in.drone == DroneState::kLanded) {
            enter(SupervisorState::kLanded, TransitionReason::kLinkUp, in, out);
          } else if (init_land_ &&
                     (in.drone == DroneState::kFlying || in.drone == DroneState::kTakingOff)) {
            flew_ = true;  // found airborne with a land standing: land it
            begin_landing(TransitionReason::kOperatorLand, in, out);
          } else if (in.drone == DroneState::kFlying || in.drone == DroneState::kTakingOff) {
            // Found airborne (the daemon restarted in flight): hold, or hover on a fault.
            flew_ = true;
            hold_here(in);
            adopt_airborne(in, h, out);
          } else if (in.drone == DroneState::kLanding) {
            flew_ = true;
            begin_landing(TransitionReason::kLinkUp, in, out);
          }
        }
        // No link or no navdata yet: nothing can fly, say why.
        if (state_ == SupervisorState::kInit && flight_request(in.request)) {
          const TransitionReason why = link_blocks(in);
          refuse(why != TransitionReason::kNone ? why : TransitionReason::kNavdataLost, out);
        }
        // A land before the drone is known (it may be flying): the session
        // keeps it until navdata is read, then lands it.
        if (state_ == SupervisorState::kInit && in.request == SupervisorRequest::kLand) {
          out.flight_request = ardrone::FlightRequest::kLand;
          out.request_pending = true;
          init_land_ = true;
          const TransitionReason why = link_blocks(in);
          out.request_note = why != TransitionReason::kNone ? why : TransitionReason::kNavdataLost;
        }
        break;
      case SupervisorState::kLanded:
        update_landed(in, h, out);
        break;
      case SupervisorState::kTakingOff:
        if (in.shutdown) {
          begin_landing(TransitionReason::kShutdown, in, out);
        } else if (in.request == SupervisorRequest::kLand) {
          begin_landing(TransitionReason::kOperatorLand, in, out);
        } else if (!h.battery) {
          begin_landing(TransitionReason::kBatteryLow, in, out);
        } else {
          // A mission asked for during the take-off flies once airborne (from
          // its start point); a hold cancels one. A take-off is under way already.
          if (in.request == SupervisorRequest::kMission) mission_pending_ = true;
          if (in.request == SupervisorRequest::kHold) mission_pending_ = false;
          if (in.drone == DroneState::kFlying && in.frame_probe_failed) {
            begin_landing(TransitionReason::kFrameProbe, in, out);
          } else if (in.drone == DroneState::kFlying && in.frame_probe_done) {
            adopt_airborne(in, h, out);
          } else if (in.drone == DroneState::kFlying) {
            // The frame probe flies the drone (hover and its own small moves): wait for it.
          } else if (seconds_since(state_since_, in.now) >= settings_.takeoff_timeout_s) {
            begin_landing(TransitionReason::kTakeoffTimeout, in, out);  // clears the take-off bit
          }
        }
        // Landing instead (shutdown, the operator's land, low battery): a flight request is not for
        // now.
        if (state_ == SupervisorState::kLanding && flight_request(in.request))
          refuse(out.reason, out);
        break;
      case SupervisorState::kFlying:
        update_flying(in, h, out);
        break;
      case SupervisorState::kFailsafe:
        update_failsafe(in, h, out);
        break;
      case SupervisorState::kLanding:
        if (in.drone == DroneState::kLanded) {
          enter(SupervisorState::kLanded, TransitionReason::kDroneLanded, in, out);
        } else if (seconds_since(last_land_request_, in.now) >= settings_.land_retry_s) {
          out.flight_request = ardrone::FlightRequest::kLand;
          last_land_request_ = in.now;
        }
        if (flight_request(in.request)) refuse(TransitionReason::kOperatorLand, out);
        break;
      case SupervisorState::kEmergency:
        if (in.request == SupervisorRequest::kReset) {
          reset_pending_ = true;
          if (in.drone == DroneState::kEmergency)
            out.flight_request = ardrone::FlightRequest::kClearEmergency;
        }
        if (reset_pending_ && in.has_navdata && in.drone == DroneState::kLanded) {
          reset_pending_ = false;
          enter(SupervisorState::kLanded, TransitionReason::kOperatorReset, in, out);
        } else if (in.request == SupervisorRequest::kTakeoff ||
                   in.request == SupervisorRequest::kHold ||
                   in.request == SupervisorRequest::kMission) {
          refuse(TransitionReason::kOperatorEmergency, out);
        }
        break;
    }
  }

  out.state = state_;
  switch (state_) {
    case SupervisorState::kInit:
    case SupervisorState::kLanded:
    case SupervisorState::kEmergency:
      out.demand = ControlDemand::kIdle;
      break;
    case SupervisorState::kTakingOff:
    case SupervisorState::kLanding:
    case SupervisorState::kFailsafe:
      out.demand = ControlDemand::kHover;
      break;
    case SupervisorState::kFlying:
      out.demand = mission_running_ ? ControlDemand::kMission : ControlDemand::kHold;
      break;
  }
  out.hold_target = hold_target_;
  out.on_mission = mission_running_ || mission_pending_;
  if (state_ == SupervisorState::kFailsafe) {
    out.fault = fault_;
    out.fault_s = seconds_since(failsafe_since_, in.now);
  }
  out.may_exit =
      in.shutdown && (state_ == SupervisorState::kInit || state_ == SupervisorState::kLanded ||
                      state_ == SupervisorState::kEmergency);
  return out.transition ? SupervisorResult::kTransition : SupervisorResult::kSteady;
}

void Supervisor::adopt_airborne(const SupervisorInput& in, const Health& h, SupervisorOutput& out) {
  flew_ = true;
  hold_here(in);
  if (h.fault == TransitionReason::kBatteryLow) {
    begin_landing(h.fault, in, out);
  } else if (h.fault != TransitionReason::kNone) {
    fault_ = h.fault;
    enter(SupervisorState::kFailsafe, h.fault, in, out);
  } else {
    enter(SupervisorState::kFlying, TransitionReason::kDroneAirborne, in, out);
  }
}

void Supervisor::update_landed(const SupervisorInput& in, const Health& h, SupervisorOutput& out) {
  if (in.drone == DroneState::kFlying || in.drone == DroneState::kTakingOff) {
    // Taken off by someone else (or the daemon's land was cancelled): hold it.
    flew_ = true;
    hold_here(in);
    adopt_airborne(in, h, out);
    return;
  }
  // The daemon never takes off unless told to take off (docs/flying.md): a
  // mission or a hold on the ground is refused, not turned into a take-off.
  if (in.request == SupervisorRequest::kMission || in.request == SupervisorRequest::kHold)
    refuse(TransitionReason::kNotFlying, out);
  if (in.request == SupervisorRequest::kLand) {
    out.request_in_effect = true;
    out.request_note = TransitionReason::kDroneLanded;
  }
  const bool operator_wants = in.request == SupervisorRequest::kTakeoff;
  const bool autostart_wants = in.autostart && !autostart_used_;
  if (!operator_wants && !autostart_wants) return;
  // Why a take-off may not happen now (autostart waits: the daemon logs why).
  TransitionReason blocked = TransitionReason::kNone;
  const TransitionReason link = link_blocks(in);
  if (in.shutdown) {
    blocked = TransitionReason::kShutdown;
  } else if (!h.navdata || in.drone != DroneState::kLanded) {
    blocked = TransitionReason::kNavdataLost;
  } else if (link != TransitionReason::kNone) {
    blocked = link;
  } else if (!h.mocap) {
    blocked = TransitionReason::kMocapStale;
  } else if (in.battery_pct < settings_.battery_takeoff_pct) {
    blocked = TransitionReason::kBatteryLow;
  } else if (!h.inside) {
    blocked = TransitionReason::kGeofence;
  } else if (!in.frame_ground_ok) {
    blocked = TransitionReason::kFrameGround;
  }
  if (blocked != TransitionReason::kNone) {
    if (operator_wants) {
      refuse(blocked, out);
    } else {
      out.autostart_waiting = blocked;
    }
    return;
  }
  out.flight_request = ardrone::FlightRequest::kTakeoff;
  flew_ = true;
  autostart_flight_ = !operator_wants;
  if (!operator_wants) autostart_used_ = true;
  const TransitionReason reason =
      operator_wants ? TransitionReason::kOperatorTakeoff : TransitionReason::kAutostart;
  enter(SupervisorState::kTakingOff, reason, in, out);
  // After enter(): autostart flies the mission once airborne.
  mission_pending_ = !operator_wants;
}

void Supervisor::update_flying(const SupervisorInput& in, const Health& h, SupervisorOutput& out) {
  if (in.shutdown) return begin_landing(TransitionReason::kShutdown, in, out);
  if (in.request == SupervisorRequest::kLand)
    return begin_landing(TransitionReason::kOperatorLand, in, out);
  if (in.drone == DroneState::kLanded)
    return enter(SupervisorState::kLanded, TransitionReason::kDroneLandedUnexpected, in, out);
  if (in.drone == DroneState::kLanding)
    return begin_landing(TransitionReason::kDroneLandedUnexpected, in, out);
  if (h.fault == TransitionReason::kBatteryLow) return begin_landing(h.fault, in, out);
  if (h.fault != TransitionReason::kNone) {
    if (in.request == SupervisorRequest::kHold || in.request == SupervisorRequest::kMission ||
        in.request == SupervisorRequest::kTakeoff)
      refuse(h.fault, out);
    fault_ = h.fault;
    enter(SupervisorState::kFailsafe, h.fault, in, out);
    return;
  }

  if (in.drone != DroneState::kFlying && (mission_running_ || mission_pending_)) {
    // A mission flies only while the drone says it flies: hold where it is.
    mission_running_ = false;
    mission_pending_ = false;
    hold_here(in);
    enter(SupervisorState::kFlying, TransitionReason::kDroneNotFlying, in, out);
    if (in.request == SupervisorRequest::kMission || in.request == SupervisorRequest::kTakeoff)
      refuse(TransitionReason::kDroneNotFlying, out);
    return;
  }
  if (in.request == SupervisorRequest::kHold) {
    mission_running_ = false;
    mission_pending_ = false;
    hold_here(in);
    enter(SupervisorState::kFlying, TransitionReason::kOperatorHold, in, out);
    return;
  }
  if (in.request == SupervisorRequest::kMission) {
    // Healthy here already (no fault above); the drone must say it is flying.
    if (in.drone != DroneState::kFlying) {
      refuse(TransitionReason::kDroneNotFlying, out);
    } else {
      mission_running_ = false;
      mission_pending_ = true;
      enter(SupervisorState::kFlying, TransitionReason::kOperatorMission, in, out);
    }
    return;
  }
  if (in.request == SupervisorRequest::kTakeoff) refuse(TransitionReason::kDroneAirborne, out);

  if (mission_pending_) {
    hold_target_ = in.mission_start;
    if (!approach_timed_) {
      approach_timed_ = true;
      approach_since_ = in.now;
    }
    const double dx = in.position[0] - in.mission_start(0);
    const double dy = in.position[1] - in.mission_start(1);
    const double dz = in.position[2] - in.mission_start(2);
    const double distance = std::sqrt(dx * dx + dy * dy + dz * dz);
    const bool timed_out =
        seconds_since(approach_since_, in.now) >= settings_.mission_start_timeout_s;
    // Mocap and navdata are healthy and the drone flies here: every fault and
    // a drone not flying returned above, so reaching the start point, slowly, is enough.
    const double speed =
        std::sqrt(in.velocity[0] * in.velocity[0] + in.velocity[1] * in.velocity[1] +
                  in.velocity[2] * in.velocity[2]);
    const bool slow = !in.has_velocity || speed <= settings_.mission_start_speed_m_s;
    if (slow && (distance <= settings_.mission_start_radius_m ||
                 (timed_out && distance <= settings_.mission_start_wide_radius_m))) {
      mission_pending_ = false;
      mission_running_ = true;
      out.start_mission = true;
      enter(SupervisorState::kFlying,
            distance <= settings_.mission_start_radius_m ? TransitionReason::kMissionStarted
                                                         : TransitionReason::kMissionStartedWide,
            in, out);
    } else if (timed_out) {
      // Too far off to start from here: hovering short of it for ever helps nobody.
      mission_pending_ = false;
      if (autostart_flight_) return begin_landing(TransitionReason::kMissionStartTimeout, in, out);
      enter(SupervisorState::kFlying, TransitionReason::kMissionStartTimeout, in, out);
    }
  } else if (mission_running_ && in.mission_aborted) {
    return begin_landing(TransitionReason::kTargetLost, in, out);
  } else if (mission_running_ && in.mission_finished) {
    if (autostart_flight_) return begin_landing(TransitionReason::kMissionComplete, in, out);
    mission_running_ = false;
    hold_here(in);
    enter(SupervisorState::kFlying, TransitionReason::kMissionComplete, in, out);
  }
}

void Supervisor::update_failsafe(const SupervisorInput& in, const Health& h,
                                 SupervisorOutput& out) {
  if (in.shutdown) return begin_landing(TransitionReason::kShutdown, in, out);
  if (in.request == SupervisorRequest::kLand)
    return begin_landing(TransitionReason::kOperatorLand, in, out);
  if (in.drone == DroneState::kLanded)
    return enter(SupervisorState::kLanded, TransitionReason::kDroneLandedUnexpected, in, out);
  if (in.drone == DroneState::kLanding)
    return begin_landing(TransitionReason::kDroneLandedUnexpected, in, out);
  if (h.fault == TransitionReason::kBatteryLow) return begin_landing(h.fault, in, out);
  if (in.request == SupervisorRequest::kHold || in.request == SupervisorRequest::kMission ||
      in.request == SupervisorRequest::kTakeoff)
    refuse(fault_, out);

  if (h.fault == TransitionReason::kNone) {
    // Recovered within the grace period: resume the mission if so configured.
    // Otherwise an autostart flight (nobody watching) lands; an operator's holds.
    if (settings_.resume_mission && (interrupted_running_ || interrupted_pending_)) {
      // Navdata back but not yet saying what the drone does (bootstrap after a
      // reboot): keep hovering, the grace period still running.
      if (in.drone == DroneState::kUnknown) {
        if (seconds_since(failsafe_since_, in.now) >= grace_s(fault_))
          begin_landing(fault_, in, out);
        return;
      }
      enter(SupervisorState::kFlying, TransitionReason::kRecovered, in, out);
      mission_running_ = interrupted_running_;
      mission_pending_ = interrupted_pending_;
      return;
    }
    if (autostart_flight_) return begin_landing(fault_, in, out);
    hold_here(in);
    enter(SupervisorState::kFlying, TransitionReason::kRecovered, in, out);
    return;
  }
  if (h.fault != fault_) {
    fault_ = h.fault;  // reported; the grace period runs from the first fault
    enter(SupervisorState::kFailsafe, h.fault, in, out);
  }
  if (seconds_since(failsafe_since_, in.now) >= grace_s(fault_)) begin_landing(fault_, in, out);
}

}  // namespace quadtrack::daemon
