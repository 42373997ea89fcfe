// FlightThread::publish_status: the status snapshot the service thread
// serves (quadtrackctl status, STATUS=, telemetry) and main reads at exit.
#include <cmath>

#include "flight_thread.hpp"
#include "quadtrack/daemon/reason_text.hpp"

namespace quadtrack::daemon {

void FlightThread::publish_status() {
  const FlightLoopOutput& out = core_.output();
  const ardrone::SessionStatus& session = core_.session();
  DaemonStatus s;
  set_text(s.state, shown_state(out.supervisor.state, session));
  set_text(s.mission, out.mission);
  set_text(s.reason, reports_.last_transition());
  set_text(s.realtime, realtime_);
  const mocap::LinkState mocap_state = mocap_->state();
  const bool fresh = out.pose_age_s * 1e3 <= settings_.mocap.stale_ms;  // false for NaN
  if (mocap_state == mocap::LinkState::kLinked && !fresh) {
    // The server answers but the tracker is silent (or its poses stopped).
    const std::string& tracker = settings_.mocap.subscriptions.front().tracker;
    set_text(s.mocap_link, (std::isnan(out.pose_age_s) ? "linked, no reports for "
                                                       : "linked, stale reports for ") +
                               tracker);
  } else {
    set_text(s.mocap_link, mocap::to_string(mocap_state));
  }
  set_text(s.drone_link, session.degraded ? std::string_view("degraded")
                                          : ardrone::to_string(session.link));
  s.uptime_s = seconds_since(start_time_, Clock::now());
  s.d_m = known_distance(out);
  if (out.follow) {
    set_text(s.target_state, control::to_string(out.follow_status.state));
    set_text(s.target_reason, reports_.last_follow_event());
    s.target_age_ms = out.follow_status.target_age_s * 1e3;
    s.target_speed_mps = out.follow_status.target_speed_mps;
  }
  s.battery_pct = out.battery_pct;
  s.pose_age_ms = out.pose_age_s * 1e3;
  s.navdata_age_ms = out.navdata_age_s * 1e3;
  s.latency_us_p50 = latency_us_.percentile(50);
  s.latency_us_p99 = latency_us_.percentile(99);
  s.latency_us_max = latency_us_.max();
  s.jitter_us_p50 = jitter_us_.percentile(50);
  s.jitter_us_p99 = jitter_us_.percentile(99);
  s.jitter_us_max = jitter_us_.max();
  s.compute_us_p50 = compute_us_.percentile(50);
  s.compute_us_p99 = compute_us_.percentile(99);
  s.compute_us_max = compute_us_.max();
  const FlightLoopCounters& c = core_.loop().counters();
  s.deadline_misses = c.deadline_misses;
  s.ticks = c.ticks;
  s.airborne_ticks = airborne_ticks_;
  s.poses = poses_;
  s.poses_refused = c.poses_refused;
  s.commands_sent = commands_sent_;
  const ardrone::SessionCounters& n = session.counters;
  s.at_datagrams = n.at_datagrams_sent;
  s.at_commands = n.at_commands_sent;
  s.send_errors = n.send_errors;
  s.navdata_accepted = n.navdata.accepted;
  s.navdata_rejected = n.navdata.rejected_total();
  s.navdata_foreign = sockets_.foreign();
  s.navdata_stale = n.navdata_stale;
  s.navdata_missing = n.navdata_missing;
  s.drone_reconnects = n.reconnects;
  s.at_sends_deferred = n.at_sends_deferred;
  const mocap::ClientCounters& m = mocap_->counters();
  s.mocap_datagrams = m.datagrams;
  s.mocap_rejected = m.rejected.total();
  s.mocap_rejected_source = m.rejected_source;
  s.mocap_udp_foreign = m.udp_foreign;
  s.mocap_rejected_pose = m.rejected_pose;
  s.mocap_udp_lost = m.udp_lost;
  s.mocap_udp_out_of_order = m.udp_out_of_order;
  s.mocap_udp_jumps = m.udp_jumps;
  s.mocap_late_reports = m.late_reports;
  s.mocap_reconnects = m.reconnects;
  if (recorder_) {
    s.pcap_records = recorder_->records();
    s.pcap_dropped = recorder_->dropped();
  }
  set_text(s.flight_log, flight_log_.current_path());
  s.flight_log_rows = flight_log_.rows();
  s.flight_log_dropped = flight_log_.dropped();
  shared_.status.store(s);
}

}  // namespace quadtrack::daemon
