#include "quadtrack/daemon/io/telemetry.hpp"

#include <asio/ip/address_v4.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "quadtrack/config/schema.hpp"

namespace quadtrack::daemon {

TelemetrySettings TelemetrySettings::from_config(const config::Config& config) {
  const config::SchemaReader r(config, kTelemetrySchema, "telemetry");
  TelemetrySettings s;
  s.enabled = r.flag("enabled");
  s.address = r.text("address");
  asio::error_code error;
  asio::ip::make_address_v4(s.address, error);
  if (error)
    throw config::ConfigError(r.key("address"), "'" + s.address + "' is not an IPv4 address");
  s.port = r.integer("port");
  s.rate_hz = r.number("rate_hz");
  return s;
}

namespace {

// A JSON string of a fixed field: printable ASCII kept, quotes and backslashes
// escaped, anything else replaced, so the datagram is always valid JSON.
template <std::size_t N>
const char* json_text(const char (&field)[N], char (&out)[2 * N + 1]) {
  std::size_t j = 0;
  for (std::size_t i = 0; i < N && field[i] != '\0'; ++i) {
    const char c = field[i];
    if (c == '"' || c == '\\') out[j++] = '\\';
    out[j++] = (c >= 0x20 && c < 0x7f) ? c : '?';
  }
  out[j] = '\0';
  return out;
}

void json_number(double v, int precision, char (&out)[32]) {
  if (std::isfinite(v)) {
    std::snprintf(out, sizeof out, "%.*g", precision, v);
  } else {
    std::snprintf(out, sizeof out, "null");
  }
}

}  // namespace

std::size_t format_telemetry(const DaemonStatus& s, double timestamp_s, char* buffer,
                             std::size_t size) noexcept {
  char state[2 * sizeof s.state + 1];
  char mission[2 * sizeof s.mission + 1];
  // Unknown figures (NaN: no pose yet, no navdata) are null, never 0.
  const double figures[] = {s.d_m,
                            s.battery_pct,
                            s.pose_age_ms,
                            s.navdata_age_ms,
                            s.latency_us_p50,
                            s.latency_us_p99,
                            s.latency_us_max,
                            s.jitter_us_p50,
                            s.jitter_us_p99,
                            s.jitter_us_max,
                            s.compute_us_p50,
                            s.compute_us_p99,
                            s.compute_us_max};
  constexpr int kPrecision[] = {6, 4, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6, 6};
  char f[13][32];
  for (std::size_t i = 0; i < 13; ++i) json_number(figures[i], kPrecision[i], f[i]);
  const int n = std::snprintf(
      buffer, size,
      "{\"timestamp\":%.6f,\"quadtrackd\":{\"state\":\"%s\",\"mission\":\"%s\","
      "\"d_m\":%s,\"battery_pct\":%s,\"pose_age_ms\":%s,\"navdata_age_ms\":%s,"
      "\"latency_us_p50\":%s,\"latency_us_p99\":%s,\"latency_us_max\":%s,"
      "\"jitter_us_p50\":%s,\"jitter_us_p99\":%s,\"jitter_us_max\":%s,"
      "\"compute_us_p50\":%s,\"compute_us_p99\":%s,\"compute_us_max\":%s,"
      "\"deadline_misses\":%llu,\"ticks\":%llu,\"poses\":%llu,\"commands_sent\":%llu,"
      "\"flight_log_dropped\":%llu}}",
      timestamp_s, json_text(s.state, state), json_text(s.mission, mission), f[0], f[1], f[2], f[3],
      f[4], f[5], f[6], f[7], f[8], f[9], f[10], f[11], f[12],
      static_cast<unsigned long long>(s.deadline_misses), static_cast<unsigned long long>(s.ticks),
      static_cast<unsigned long long>(s.poses), static_cast<unsigned long long>(s.commands_sent),
      static_cast<unsigned long long>(s.flight_log_dropped));
  if (n < 0 || static_cast<std::size_t>(n) >= size) return 0;
  return static_cast<std::size_t>(n);
}

TelemetrySender::TelemetrySender(asio::io_context& io, TelemetrySettings settings)
    : settings_(std::move(settings)),
      socket_(io),
      timer_(io),
      period_(from_seconds(1.0 / settings_.rate_hz)) {
  if (!settings_.enabled) return;
  asio::error_code error;
  destination_ = asio::ip::udp::endpoint(asio::ip::make_address_v4(settings_.address, error),
                                         static_cast<std::uint16_t>(settings_.port));
  socket_.open(asio::ip::udp::v4(), error);
  if (!error) socket_.non_blocking(true, error);
}

void TelemetrySender::start(std::function<DaemonStatus()> source) {
  if (!settings_.enabled || !socket_.is_open()) return;
  source_ = std::move(source);
  running_ = true;
  schedule();
}

void TelemetrySender::stop() {
  running_ = false;
  timer_.cancel();
}

void TelemetrySender::schedule() {
  timer_.expires_after(period_);
  timer_.async_wait([this](asio::error_code error) {
    if (error || !running_) return;
    offer(source_(), Clock::now());
    schedule();
  });
}

bool TelemetrySender::offer(const DaemonStatus& status, TimePoint now) noexcept {
  if (!settings_.enabled || !socket_.is_open()) return false;
  if (has_sent_ && now - last_sent_ < period_) return false;
  const double wall_s =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  const std::size_t n = format_telemetry(status, wall_s, buffer_.data(), buffer_.size());
  if (n == 0) {
    ++errors_;
    return false;
  }
  asio::error_code error;
  socket_.send_to(asio::buffer(buffer_.data(), n), destination_, 0, error);
  has_sent_ = true;
  last_sent_ = now;
  if (error) {
    ++errors_;  // e.g. a full socket buffer, or ICMP from a closed port: next time
    return false;
  }
  ++sent_;
  return true;
}

}  // namespace quadtrack::daemon
