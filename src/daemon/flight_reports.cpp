#include "flight_reports.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "quadtrack/daemon/reason_text.hpp"

namespace quadtrack::daemon {

namespace {

constexpr Duration kRefusalLogPeriod = std::chrono::seconds(1);  // jump-gate lines at most this often
// How often "autostart waiting: ..." may repeat while the reason stays the same.
constexpr Duration kAutostartWaitLogPeriod = std::chrono::seconds(10);

// `value` formatted, or "unknown" (NaN) for log lines.
std::string known(double value, const char* format) {
  return std::isnan(value) ? std::string("unknown") : fmt::format(fmt::runtime(format), value);
}

}  // namespace

double known_distance(const FlightLoopOutput& out) {
  return std::isnan(out.pose_age_s) ? std::numeric_limits<double>::quiet_NaN() : out.control.d_m;
}

void FlightReports::on_tick(const FlightLoopInput& in, const FlightLoopOutput& out,
                            const FlightLoop& loop, const ardrone::SessionStatus& session,
                            const char* flight_log) {
  if (out.frame_event) {
    if (out.frame.probe == ProbeState::kPassed)
      spdlog::info("frame check: {}", out.frame_message);
    else
      spdlog::warn("frame check: {}", out.frame_message);
  }
  pose_gate(in, out, loop);
  if (out.follow) follow(out);
  if (out.control.mismatch.warn) mismatch(out, flight_log);
  if (out.control.mode == control::ControlMode::kMission) {
    mission_sum_d2_ += out.control.d_m * out.control.d_m;
    mission_max_d_ = std::max(mission_max_d_, out.control.d_m);
    ++mission_ticks_;
  }
  if (out.result == SupervisorResult::kTransition) transition(out);
  if (out.supervisor.autostart_waiting != TransitionReason::kNone)
    autostart_wait(in, out, loop, session);
}

void FlightReports::on_request(SupervisorRequest request, const RequestVerdict& v,
                               const FlightLoopOutput& out) {
  const SupervisorOutput& so = out.supervisor;
  if (so.request_refused) {
    spdlog::warn("request {} refused: {}", to_string(request), v.reason);
  } else if (v.verdict != Verdict::kAccepted) {
    spdlog::info("request {} {}: {}", to_string(request), to_string(v.verdict), v.reason);
  } else if (out.result != SupervisorResult::kTransition) {
    // Accepted without a transition to show it (a mission during the
    // take-off, a land while landing): the journal says so too.
    spdlog::info("request {} accepted ({}{})", to_string(request), to_string(so.state),
                 so.on_mission ? ", mission pending or running" : "");
  }
}

void FlightReports::transition(const FlightLoopOutput& out) {
  const SupervisorOutput& so = out.supervisor;
  std::snprintf(transition_, sizeof transition_, "%s -> %s: %s", to_string(so.from),
                to_string(so.state), to_string(so.reason));
  spdlog::info("supervisor: {} (mission {}, d = {}, battery {})", transition_, out.mission,
               known(known_distance(out), "{:.3f} m"), known(out.battery_pct, "{:.0f} %"));
  if (mission_ticks_ > 0 && !so.on_mission) {
    spdlog::info("mission summary: mission {} ticks={} rms_d_m={:.5f} max_d_m={:.5f}", out.mission,
                 mission_ticks_, std::sqrt(mission_sum_d2_ / static_cast<double>(mission_ticks_)),
                 mission_max_d_);
    mission_sum_d2_ = mission_max_d_ = 0;
    mission_ticks_ = 0;
  }
}

// The estimator's jump gate: refused poses at most once a second (a
// corrupted datagram every few seconds is news, a hundred a second is not),
// a re-location always.
void FlightReports::pose_gate(const FlightLoopInput& in, const FlightLoopOutput& out,
                              const FlightLoop& loop) {
  const FlightLoopCounters& c = loop.counters();
  if (out.control.pose_result == estimation::MeasurementResult::kRelocated) {
    spdlog::warn(
        "mocap: re-located: poses out of reach of the old track agreed for "
        "control.estimator.jump_gate.relocate_s; estimate restarted at ({:.2f}, {:.2f}, {:.2f}) "
        "m ({} in all)",
        in.pose.position[0], in.pose.position[1], in.pose.position[2], c.pose_relocations);
  }
  if (c.poses_refused != poses_refused_logged_ && in.now - last_refusal_log_ >= kRefusalLogPeriod) {
    spdlog::warn("mocap: {} pose(s) refused as out of reach of the last accepted one ({} in all)",
                 c.poses_refused - poses_refused_logged_, c.poses_refused);
    poses_refused_logged_ = c.poses_refused;
    last_refusal_log_ = in.now;
  }
}

// The drone responds off its model (control/mismatch_monitor.hpp): the
// monitor says when (once, then at most every control.mismatch.repeat_s).
void FlightReports::mismatch(const FlightLoopOutput& out, const char* path) {
  const control::MismatchStatus& m = out.control.mismatch;
  spdlog::warn(
      "model mismatch: the drone responds {:.2f}x as hard as model.* predicts (its gain, or "
      "delay the model lacks), for {:.1f} s; a stiff preset may oscillate: run "
      "`quadtrack-identify {}` on this flight (best an identify mission, "
      "config/identify.yaml) and fly with its snippet",
      m.gain_ratio, m.off_s, path != nullptr && path[0] != '\0' ? path : "FLIGHT.csv");
}

// Autostart would take off but may not: why, with the figures, when the
// reason changes and then at most every kAutostartWaitLogPeriod.
void FlightReports::autostart_wait(const FlightLoopInput& in, const FlightLoopOutput& out,
                                   const FlightLoop& loop, const ardrone::SessionStatus& session) {
  const TransitionReason why = out.supervisor.autostart_waiting;
  if (why == autostart_wait_logged_ && out.now - last_autostart_wait_log_ < kAutostartWaitLogPeriod)
    return;
  autostart_wait_logged_ = why;
  last_autostart_wait_log_ = out.now;
  const SupervisorSettings& s = loop.supervisor().settings();
  char detail[128];
  describe_reason(why, session, detail, sizeof detail);
  switch (why) {
    case TransitionReason::kBatteryLow:
      spdlog::warn("autostart waiting: battery {:.0f} % < supervisor.battery_takeoff_pct {:.0f} %",
                   out.battery_pct, s.battery_takeoff_pct);
      break;
    case TransitionReason::kMocapStale:
      spdlog::warn("autostart waiting: {} (pose age {} > failsafe.mocap_stale_ms {:.0f})", detail,
                   std::isnan(out.pose_age_s) ? std::string("unknown: no pose yet")
                                              : fmt::format("{:.0f} ms", out.pose_age_s * 1e3),
                   s.mocap_stale_s * 1e3);
      break;
    case TransitionReason::kGeofence:
      spdlog::warn("autostart waiting: {} (position {:.2f}, {:.2f}, {:.2f} m)", detail,
                   in.pose.position[0], in.pose.position[1], in.pose.position[2]);
      break;
    default:
      spdlog::warn("autostart waiting: {}", detail);
      break;
  }
}

// A follow mission's events of this tick, each logged with its reason.
void FlightReports::follow(const FlightLoopOutput& out) {
  const control::FollowStatus& f = out.follow_status;
  for (int i = 0; i < f.event_count; ++i) {
    describe(f.events[static_cast<std::size_t>(i)], follow_event_, sizeof follow_event_);
    spdlog::info("follow: {} (target age {:.2f} s, speed {:.2f} m/s)", follow_event_,
                 f.target_age_s, f.target_speed_mps);
  }
}

}  // namespace quadtrack::daemon
