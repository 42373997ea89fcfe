#include "quadtrack/daemon/flight_loop.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "quadtrack/daemon/adapters.hpp"

namespace quadtrack::daemon {

namespace {

// The one call into the controller.
void run_controller(control::Controller& controller, const control::ControllerInput& in,
                    control::ControllerOutput& out) {
  controller.update(in, out);  // the verdict is also out.result
}

constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

bool flies(ControlDemand demand) {
  return demand == ControlDemand::kHold || demand == ControlDemand::kMission;
}

}  // namespace

bool idle_deadline(const FlightLoopOutput& out, const ardrone::SessionStatus& session) {
  const DroneState drone = drone_state(session.has_navdata, session.navdata);
  const bool drone_down = drone == DroneState::kUnknown || drone == DroneState::kLanded ||
                          drone == DroneState::kEmergency;
  // No pose yet (NaN) counts as no pose for long.
  return !out.airborne && drone_down && !(out.pose_age_s <= kIdleAfterNoPoseS);
}

std::size_t describe(const control::FollowEvent& e, char* buffer, std::size_t size) noexcept {
  if (buffer == nullptr || size == 0) return 0;
  const int n = e.from == e.to
                    ? std::snprintf(buffer, size, "%s: %s", control::to_string(e.to),
                                    control::to_string(e.reason))
                    : std::snprintf(buffer, size, "%s -> %s: %s", control::to_string(e.from),
                                    control::to_string(e.to), control::to_string(e.reason));
  if (n < 0) {
    buffer[0] = '\0';
    return 0;
  }
  return static_cast<std::size_t>(n) < size ? static_cast<std::size_t>(n) : size - 1;
}

FlightLoop::FlightLoop(const FlightLoopSettings& settings, const SupervisorSettings& supervisor,
                       std::vector<FlightMission> missions, TimePoint origin)
    : settings_(settings),
      supervisor_(supervisor),
      missions_(std::move(missions)),
      origin_(origin),
      frame_check_(supervisor.frame_check) {
  if (missions_.empty()) throw std::invalid_argument("FlightLoop: no mission");
  for (const auto& m : missions_) {
    if (!m.controller) throw std::invalid_argument("FlightLoop: mission without a controller");
    if (m.target > kMaxExtraTrackers)
      throw std::invalid_argument("FlightLoop: a target beyond kMaxExtraTrackers");
    follows_.push_back(dynamic_cast<const control::FollowReference*>(&m.controller->mission()));
  }
}

int FlightLoop::find_mission(const char* name) const {
  for (std::size_t i = 0; i < missions_.size(); ++i)
    if (missions_[i].name == name) return static_cast<int>(i);
  return -1;
}

void FlightLoop::update(const FlightLoopInput& in, FlightLoopOutput& out) {
  const ardrone::SessionStatus& s = *in.session;
  ++counters_.ticks;
  ++(in.cause == TickCause::kPose ? counters_.pose_ticks : counters_.deadline_ticks);
  Tick tick;
  tick.now = clock_tick(in, out);
  if (in.has_pose && !has_pose_) {
    // The controllers' clock starts here, afresh (see the constructor).
    origin_ = in.pose.receive_time;
    for (auto& m : missions_) m.controller->reset();
    last_navdata_time_ = TimePoint{};  // the navdata at hand is new to them
  }
  read_navdata(s, tick, out);
  tick.t = seconds_since(origin_, tick.now);
  const control::ControllerInput ci = run_controllers(in, s, tick, out);
  check_frame(s, tick, out);
  supervise(in, s, tick, out);
  make_command(ci, out);
}

// Time never goes back for the controllers, the supervisor and the log; the
// timing figures come from when the tick really began.
TimePoint FlightLoop::clock_tick(const FlightLoopInput& in, FlightLoopOutput& out) {
  const TimePoint now = has_last_tick_ && in.now < last_now_ ? last_now_ : in.now;
  if (now != in.now) ++counters_.late_ticks;
  last_now_ = now;
  out.now = now;

  const TimePoint started = in.started == TimePoint{} ? now : in.started;
  out.interval_s = 0;
  out.jitter_s = 0;
  out.deadline_miss = false;
  if (has_last_tick_) {
    out.interval_s = seconds_since(last_tick_, started);
    out.jitter_s = std::abs(out.interval_s - settings_.nominal_period_s);
    out.deadline_miss =
        !in.after_idle_wait && out.interval_s > settings_.miss_factor * settings_.nominal_period_s;
    if (out.deadline_miss) ++counters_.deadline_misses;
  }
  has_last_tick_ = true;
  last_tick_ = started;
  return now;
}

void FlightLoop::read_navdata(const ardrone::SessionStatus& s, Tick& tick, FlightLoopOutput& out) {
  out.navdata_age_s = s.has_navdata ? seconds_since(s.navdata_time, tick.now) : kUnknown;
  tick.new_navdata = s.has_navdata && s.navdata.has_demo && s.navdata_time != last_navdata_time_;
  if (tick.new_navdata) last_navdata_time_ = s.navdata_time;
  // Only a packet of this connection tells the battery: after a loss it is unknown.
  tick.battery_known = s.has_navdata && s.navdata.has_demo;
  out.battery_pct = tick.battery_known ? s.navdata.demo.battery_pct : kUnknown;
}

// The active mission's controller, with the supervisor's demand of the
// previous tick; the others idle along. Returns the active one's input.
control::ControllerInput FlightLoop::run_controllers(const FlightLoopInput& in,
                                                     const ardrone::SessionStatus& s, Tick& tick,
                                                     FlightLoopOutput& out) {
  control::ControllerInput ci;
  ci.t_s = tick.t;
  ci.has_pose = in.has_pose;
  if (in.has_pose) ci.pose = pose_measurement(in.pose, origin_);
  ci.has_velocity = tick.new_navdata;
  if (tick.new_navdata)
    ci.velocity = velocity_measurement(s.navdata.demo, s.navdata_time, origin_);
  ci.flying = flies(demand_);
  ci.hold = demand_ == ControlDemand::kHold;
  ci.hold_target = hold_target_;
  // A follow mission's target pose, if a new one came.
  const auto with_target = [&](std::size_t mission, control::ControllerInput& input) {
    const std::size_t target = missions_[mission].target;
    input.has_target = target > 0 && in.has_extra[target - 1];
    if (input.has_target) input.target = target_observation(in.extra[target - 1], origin_);
  };
  with_target(active_, ci);
  run_controller(*missions_[active_].controller, ci, out.control);
  // Only a pose the estimator took is news of the vehicle: one its jump gate
  // refused (a corrupted datagram) neither refreshes the mocap's freshness nor
  // moves the supervisor's position (geofence, hold point).
  const bool pose_taken = in.has_pose && estimation::accepted(out.control.pose_result);
  if (pose_taken) {
    last_pose_ = in.pose;
    has_pose_ = true;
  }
  tick.pose_taken = pose_taken;
  if (out.control.pose_result == estimation::MeasurementResult::kJump) ++counters_.poses_refused;
  if (out.control.pose_result == estimation::MeasurementResult::kRelocated)
    ++counters_.pose_relocations;
  out.pose_age_s = has_pose_ ? seconds_since(last_pose_.receive_time, tick.now) : kUnknown;
  if (missions_.size() > 1) {
    // The other missions' estimators (and targets) stay current, so switching is seamless.
    control::ControllerInput idle = ci;
    idle.flying = false;
    control::ControllerOutput ignored;
    for (std::size_t i = 0; i < missions_.size(); ++i) {
      if (i == active_) continue;
      with_target(i, idle);
      run_controller(*missions_[i].controller, idle, ignored);
    }
  }
  return ci;
}

// The mocap-frame checks, on the supervisor's state of the previous tick.
void FlightLoop::check_frame(const ardrone::SessionStatus& s, const Tick& tick,
                             FlightLoopOutput& out) {
  FrameCheckInput fi;
  fi.t_s = tick.t;
  fi.state = state_;
  fi.takeoff_began = takeoff_began_;
  fi.new_pose = tick.pose_taken;
  fi.pose_t_s = seconds_since(origin_, last_pose_.receive_time);
  fi.pose_fresh =
      has_pose_ && out.pose_age_s <= supervisor_.settings().mocap_stale_s;
  fi.pose = has_pose_ ? &last_pose_ : nullptr;
  fi.navdata_fresh = s.has_navdata && s.navdata.has_demo &&
                     out.navdata_age_s <= supervisor_.settings().navdata_stale_s;
  fi.new_navdata = tick.new_navdata;
  fi.navdata_t_s = seconds_since(origin_, s.navdata_time);
  fi.demo = s.has_navdata && s.navdata.has_demo ? &s.navdata.demo : nullptr;
  fi.drone = drone_state(s.has_navdata, s.navdata);
  fi.mocap_stale_s = supervisor_.settings().mocap_stale_s;
  frame_check_.update(fi, out.frame);
  out.frame_event = out.frame.event != nullptr;
  out.frame_message = out.frame_event ? out.frame.event : "";
}

void FlightLoop::supervise(const FlightLoopInput& in, const ardrone::SessionStatus& s,
                           const Tick& tick, FlightLoopOutput& out) {
  std::size_t candidate = active_;
  if (in.request == SupervisorRequest::kMission && in.mission >= 0 &&
      static_cast<std::size_t>(in.mission) < missions_.size())
    candidate = static_cast<std::size_t>(in.mission);
  const SupervisorInput si = supervisor_input(in, s, tick, candidate, out);
  out.result = supervisor_.update(si, out.supervisor);
  const SupervisorOutput& so = out.supervisor;
  if (out.result == SupervisorResult::kTransition) ++counters_.transitions;
  if (so.request_refused) ++counters_.refused_requests;
  if (in.request == SupervisorRequest::kMission && !so.request_refused && candidate != active_) {
    active_ = candidate;
    // Its estimator ran on every tick (above): keep it, or the switch is an
    // estimate fault (a failsafe tick) in flight.
    missions_[active_].controller->reset_control();
  }
  if (so.start_mission) missions_[active_].controller->start_mission(tick.t);
  demand_ = so.demand;
  hold_target_ = so.hold_target;
  state_ = so.state;
  takeoff_began_ = so.flight_request == ardrone::FlightRequest::kTakeoff;
  if (so.request_refused && so.refused_because == TransitionReason::kFrameGround)
    out.frame_message = frame_check_.ground_message();
}

SupervisorInput FlightLoop::supervisor_input(const FlightLoopInput& in,
                                             const ardrone::SessionStatus& s, const Tick& tick,
                                             std::size_t candidate,
                                             const FlightLoopOutput& out) const {
  SupervisorInput si;
  si.now = tick.now;
  si.link_ready = s.link == ardrone::LinkState::kReady;
  si.config_failed = s.link == ardrone::LinkState::kConfigFailed;
  si.drone = drone_state(s.has_navdata, s.navdata);
  si.has_navdata = s.has_navdata;
  si.navdata_age_s = out.navdata_age_s;
  si.has_pose = has_pose_;
  si.pose_age_s = out.pose_age_s;
  si.position = last_pose_.position;
  si.yaw_rad = last_pose_.yaw;
  si.has_velocity = s.has_navdata && s.navdata.has_demo;
  if (si.has_velocity) {
    const auto& demo = s.navdata.demo;
    si.velocity = {demo.vx_mm_s * 1e-3, demo.vy_mm_s * 1e-3, demo.vz_mm_s * 1e-3};
  }
  // Unknown is not low: the navdata failsafe covers a drone we cannot hear.
  si.battery_pct = tick.battery_known ? out.battery_pct : 100.0;
  si.controller = flies(demand_) ? controller_verdict(out.control) : ControllerVerdict::kOk;
  si.mission_finished = demand_ == ControlDemand::kMission && out.control.reference.finished;
  si.mission_aborted = demand_ == ControlDemand::kMission && out.control.reference.abort;
  si.mission_start = missions_[candidate].controller->mission().sample(0.0).w;
  si.request = in.request;
  si.autostart = settings_.autostart;
  si.shutdown = in.shutdown;
  si.frame_ground_ok = out.frame.ground_ok;
  si.frame_probe_done = out.frame.probe_done;
  si.frame_probe_failed = out.frame.probe_failed;
  si.frame_mismatch = out.frame.mismatch;
  si.has_mocap_velocity = out.frame.has_velocity;
  si.mocap_velocity = out.frame.velocity;
  return si;
}

void FlightLoop::make_command(const control::ControllerInput& ci, FlightLoopOutput& out) {
  const SupervisorOutput& so = out.supervisor;
  out.command = session_command(out.control, so);
  // The controller's first tick under command after a hover is a cold start at
  // horizon 0 (u = 0 exactly): that goes as hover, not as a progressive PCMD of
  // nothing (docs/protocols/ardrone.md §7 step 9); the next tick carries a solve.
  if (ci.flying && !controller_flew_ && !out.command.hover && (out.command.u.array() == 0.0).all())
    out.command.hover = true;
  controller_flew_ = ci.flying;
  // The frame probe's own small moves (body frame, open loop) while it runs.
  if (so.state == SupervisorState::kTakingOff && out.frame.probe_command) {
    out.command.hover = false;
    out.command.u = out.frame.u;
  }
  out.flight_request = so.flight_request;
  out.mission = missions_[active_].name.c_str();
  out.follow = follows_[active_] != nullptr;
  if (out.follow) out.follow_status = follows_[active_]->status();
  out.airborne = so.state == SupervisorState::kTakingOff || so.state == SupervisorState::kFlying ||
                 so.state == SupervisorState::kFailsafe || so.state == SupervisorState::kLanding;
}

}  // namespace quadtrack::daemon
