// What quadtrackd reports about itself: the flight thread fills one of these
// per tick and stores it in a quadtrack::LatestValue<DaemonStatus>; the
// service thread loads it to answer `quadtrackctl status`, to send telemetry
// and to build the systemd STATUS= line. Trivially copyable (fixed char
// fields), so the hand-over neither locks nor allocates.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace quadtrack::daemon {

struct DaemonStatus {
  char state[24] = {};     // supervisor state: "landed", "flying", "failsafe", ...
  char mission[64] = {};   // mission being flown (or configured), "" if none
  char reason[96] = {};    // why the supervisor is in this state (last transition)
  char realtime[96] = {};  // what real-time settings were granted, e.g. "SCHED_FIFO 50, mlockall"
  char flight_log[256] = {};  // path of the current (or last) flight-log CSV, "" if none
  char mocap_link[64] = {};   // e.g. "linked", "requesting", "linked, no reports for drone1"
  char drone_link[16] = {};   // e.g. "ready", "connecting", "lost"

  // Unknown is NaN (null in JSON, "unknown" in text): no pose yet, no navdata
  // on this connection.
  double uptime_s = 0.0;
  double d_m = 0.0;             // distance to the target now (m)
  double battery_pct = 0.0;     // navdata battery (%)
  double pose_age_ms = 0.0;     // age of the newest mocap pose at the last tick
  double navdata_age_ms = 0.0;  // age of the newest navdata at the last tick
  // A follow mission (mission.type follow): its state ("tracking", "holding",
  // ...; "" for other missions), its last event, the target's age and speed.
  char target_state[16] = {};
  char target_reason[64] = {};  // e.g. "tracking -> holding: target_stale"
  double target_age_ms = -1.0;  // -1: no target pose yet (or not a follow mission)
  double target_speed_mps = 0.0;

  // Pose-to-command latency, tick-interval jitter and tick compute time (us),
  // from daemon::TimingStats over the flight (or since start).
  double latency_us_p50 = 0.0, latency_us_p99 = 0.0, latency_us_max = 0.0;
  double jitter_us_p50 = 0.0, jitter_us_p99 = 0.0, jitter_us_max = 0.0;
  double compute_us_p50 = 0.0, compute_us_p99 = 0.0, compute_us_max = 0.0;

  std::uint64_t deadline_misses = 0;     // ticks later than the deadline
  std::uint64_t ticks = 0;               // control-loop ticks
  std::uint64_t airborne_ticks = 0;      // ticks while airborne: each offers a flight-log row
  std::uint64_t poses = 0;               // mocap poses received
  std::uint64_t poses_refused = 0;       // of them, refused as out of reach (jump gate)
  std::uint64_t commands_sent = 0;       // AT datagrams the loop's ticks sent (none on the ground)
  std::uint64_t at_sends_deferred = 0;   // loop ticks held back by drone.min_at_interval_ms
  std::uint64_t at_datagrams = 0;        // AT datagrams the session sent (loop and keep-alive)
  std::uint64_t at_commands = 0;         // AT commands in them
  std::uint64_t send_errors = 0;         // datagrams the session's sockets refused
  // The drone link (ardrone::SessionCounters): navdata packets decoded,
  // rejected (each counted once, by its first fault), from another sender,
  // stale (not above the last number), sequence numbers skipped; reconnects.
  std::uint64_t navdata_accepted = 0;
  std::uint64_t navdata_rejected = 0;
  std::uint64_t navdata_foreign = 0;
  std::uint64_t navdata_stale = 0;
  std::uint64_t navdata_missing = 0;
  std::uint64_t drone_reconnects = 0;
  std::uint64_t mocap_datagrams = 0;     // VRPN UDP datagrams read from the server
  // The mocap link (mocap::ClientCounters): datagrams refused (malformed, from
  // another sender than the server, from the server's address on another port,
  // poses out of reach), UDP sequence numbers missed, late or far ahead, reconnects.
  std::uint64_t mocap_rejected = 0;
  std::uint64_t mocap_rejected_source = 0;
  std::uint64_t mocap_udp_foreign = 0;
  std::uint64_t mocap_rejected_pose = 0;
  std::uint64_t mocap_udp_lost = 0;
  std::uint64_t mocap_udp_out_of_order = 0;
  std::uint64_t mocap_udp_jumps = 0;
  std::uint64_t mocap_late_reports = 0;
  std::uint64_t mocap_reconnects = 0;
  std::uint64_t flight_log_rows = 0;     // rows written to the flight log
  std::uint64_t flight_log_dropped = 0;  // rows dropped (writer behind, or size cap)
  std::uint64_t pcap_records = 0;        // datagrams written by --record
  std::uint64_t pcap_dropped = 0;        // datagrams dropped by --record
};

// Copies `text` into a fixed field, truncating, always NUL-terminated.
// Allocates nothing: the flight thread uses it.
template <std::size_t N>
void set_text(char (&field)[N], std::string_view text) noexcept {
  const std::size_t n = text.size() < N - 1 ? text.size() : N - 1;
  for (std::size_t i = 0; i < n; ++i) field[i] = text[i];
  field[n] = '\0';
}

// One JSON object (no newline) with every field above, under the names of
// `quadtrackctl status --json` (issue 8). Non-finite numbers become null.
// Service thread only (allocates).
std::string to_json(const DaemonStatus& status);

// A one-line health summary for systemd's STATUS= and logs, e.g.
// "flying square d=0.12m battery=81% latency p99=240us misses=0".
// Writes at most `size` bytes including the NUL; returns the length written.
// Allocates nothing.
std::size_t format_summary(const DaemonStatus& status, char* buffer, std::size_t size) noexcept;

}  // namespace quadtrack::daemon
