#include "quadtrack/daemon/io/daemon_status.hpp"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>

namespace quadtrack::daemon {
namespace {

template <std::size_t N>
std::string text(const char (&field)[N]) {
  return std::string(field, ::strnlen(field, N));  // a field without its NUL is still bounded
}

nlohmann::json number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

template <std::size_t N>
void copy_bounded(char (&out)[N], const char (&field)[N]) {
  const std::size_t n = ::strnlen(field, N - 1);
  std::memcpy(out, field, n);
  out[n] = '\0';
}

template <std::size_t N>
void figure(char (&out)[N], double value, const char* format) {
  if (std::isfinite(value)) {
    std::snprintf(out, N, format, value);
  } else {
    std::snprintf(out, N, "unknown");
  }
}

}  // namespace

std::string to_json(const DaemonStatus& s) {
  nlohmann::json j;
  j["state"] = text(s.state);
  j["mission"] = text(s.mission);
  j["reason"] = text(s.reason);
  j["realtime"] = text(s.realtime);
  j["flight_log"] = text(s.flight_log);
  j["mocap_link"] = text(s.mocap_link);
  j["drone_link"] = text(s.drone_link);
  j["uptime_s"] = number(s.uptime_s);
  j["d_m"] = number(s.d_m);
  j["battery_pct"] = number(s.battery_pct);
  j["pose_age_ms"] = number(s.pose_age_ms);
  j["navdata_age_ms"] = number(s.navdata_age_ms);
  j["target_state"] = text(s.target_state);
  j["target_reason"] = text(s.target_reason);
  j["target_age_ms"] = number(s.target_age_ms);
  j["target_speed_mps"] = number(s.target_speed_mps);
  j["latency_us_p50"] = number(s.latency_us_p50);
  j["latency_us_p99"] = number(s.latency_us_p99);
  j["latency_us_max"] = number(s.latency_us_max);
  j["jitter_us_p50"] = number(s.jitter_us_p50);
  j["jitter_us_p99"] = number(s.jitter_us_p99);
  j["jitter_us_max"] = number(s.jitter_us_max);
  j["compute_us_p50"] = number(s.compute_us_p50);
  j["compute_us_p99"] = number(s.compute_us_p99);
  j["compute_us_max"] = number(s.compute_us_max);
  j["deadline_misses"] = s.deadline_misses;
  j["ticks"] = s.ticks;
  j["airborne_ticks"] = s.airborne_ticks;
  j["poses"] = s.poses;
  j["poses_refused"] = s.poses_refused;
  j["commands_sent"] = s.commands_sent;
  j["at_sends_deferred"] = s.at_sends_deferred;
  j["at_datagrams"] = s.at_datagrams;
  j["at_commands"] = s.at_commands;
  j["send_errors"] = s.send_errors;
  j["navdata_accepted"] = s.navdata_accepted;
  j["navdata_rejected"] = s.navdata_rejected;
  j["navdata_foreign"] = s.navdata_foreign;
  j["navdata_stale"] = s.navdata_stale;
  j["navdata_missing"] = s.navdata_missing;
  j["drone_reconnects"] = s.drone_reconnects;
  j["mocap_datagrams"] = s.mocap_datagrams;
  j["mocap_rejected"] = s.mocap_rejected;
  j["mocap_rejected_source"] = s.mocap_rejected_source;
  j["mocap_udp_foreign"] = s.mocap_udp_foreign;
  j["mocap_rejected_pose"] = s.mocap_rejected_pose;
  j["mocap_udp_lost"] = s.mocap_udp_lost;
  j["mocap_udp_out_of_order"] = s.mocap_udp_out_of_order;
  j["mocap_udp_jumps"] = s.mocap_udp_jumps;
  j["mocap_late_reports"] = s.mocap_late_reports;
  j["mocap_reconnects"] = s.mocap_reconnects;
  j["flight_log_rows"] = s.flight_log_rows;
  j["flight_log_dropped"] = s.flight_log_dropped;
  j["pcap_records"] = s.pcap_records;
  j["pcap_dropped"] = s.pcap_dropped;
  // Text fields may hold bytes that are not UTF-8 (a path): replace, never throw.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::size_t format_summary(const DaemonStatus& s, char* buffer, std::size_t size) noexcept {
  if (buffer == nullptr || size == 0) return 0;
  char state[sizeof s.state];
  char mission[sizeof s.mission];
  copy_bounded(state, s.state);
  copy_bounded(mission, s.mission);
  // Unknown figures (NaN) read "unknown", never a number.
  char d[24], battery[24], pose_age[24];
  figure(d, s.d_m, "%.2fm");
  figure(battery, s.battery_pct, "%.0f%%");
  figure(pose_age, s.pose_age_ms, "%.0fms");
  const int n = std::snprintf(
      buffer, size,
      "%s%s%s d=%s battery=%s pose_age=%s latency p99=%.0fus jitter p99=%.0fus misses=%llu",
      state[0] != '\0' ? state : "unknown", mission[0] != '\0' ? " " : "", mission, d, battery,
      pose_age, s.latency_us_p99, s.jitter_us_p99,
      static_cast<unsigned long long>(s.deadline_misses));
  if (n < 0) {
    buffer[0] = '\0';
    return 0;
  }
  return static_cast<std::size_t>(n) < size ? static_cast<std::size_t>(n) : size - 1;
}

}  // namespace quadtrack::daemon
