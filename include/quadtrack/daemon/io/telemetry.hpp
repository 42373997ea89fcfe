// Live telemetry: the daemon's status as one JSON object per UDP datagram,
// the form PlotJuggler's "UDP server" (JSON message protocol, "timestamp"
// field as time) reads: {"timestamp":<s since the epoch>,"quadtrackd":{...}}.
// Rate-limited (telemetry.rate_hz), formatted into a preallocated buffer,
// sent non-blocking (a full socket buffer drops the datagram, counted).
//
// In quadtrackd, on the service thread (from the status the flight thread publishes),
//   TelemetrySender telemetry(service_io, TelemetrySettings::from_config(cfg));
//   telemetry.start([&] { return status_slot.load(); });   // no-op if disabled
// offer() is the rate-limited step start() runs on its timer (tests call it).
#pragma once

#include <array>
#include <asio/io_context.hpp>
#include <asio/ip/udp.hpp>
#include <asio/steady_timer.hpp>
#include <cstdint>
#include <functional>
#include <string>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/daemon/io/daemon_io_schema.hpp"
#include "quadtrack/daemon/io/daemon_status.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::daemon {

struct TelemetrySettings {
  bool enabled = kTelemetrySchema.flag("enabled");  // defaults: daemon/io/daemon_io_schema.hpp
  std::string address{kTelemetrySchema.text("address")};  // IPv4 (loopback or LAN)
  int port = kTelemetrySchema.integer("port");
  double rate_hz = kTelemetrySchema.number("rate_hz");

  // Throws config::ConfigError naming the key.
  static TelemetrySettings from_config(const config::Config& config);
};

// Formats one datagram (no newline) into `buffer`; returns its length, 0 if it did not fit.
std::size_t format_telemetry(const DaemonStatus& status, double timestamp_s, char* buffer,
                             std::size_t size) noexcept;

class TelemetrySender {
 public:
  TelemetrySender(asio::io_context& io, TelemetrySettings settings);

  // Sends offer(source(), now) on a timer at rate_hz until stop(); does nothing if disabled.
  void start(std::function<DaemonStatus()> source);
  void stop();

  // Sends `status` if at least 1/rate_hz passed since the last datagram sent;
  // returns whether it sent. Allocates nothing.
  bool offer(const DaemonStatus& status, TimePoint now) noexcept;

  std::uint64_t sent() const noexcept { return sent_; }
  std::uint64_t send_errors() const noexcept { return errors_; }

 private:
  void schedule();

  TelemetrySettings settings_;
  asio::ip::udp::socket socket_;
  asio::ip::udp::endpoint destination_;
  asio::steady_timer timer_;
  std::function<DaemonStatus()> source_;
  Duration period_;
  bool has_sent_ = false;
  TimePoint last_sent_{};
  std::array<char, 4096> buffer_{};
  std::uint64_t sent_ = 0;
  std::uint64_t errors_ = 0;
  bool running_ = false;
};

}  // namespace quadtrack::daemon
