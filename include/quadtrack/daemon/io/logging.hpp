// quadtrackd's log: spdlog, asynchronous (a bounded queue and one writer
// thread; a full queue overwrites the oldest message rather than blocking the
// flight thread), to stderr. Under systemd (JOURNAL_STREAM set, stderr
// connected to the journal) each line starts with the journald priority
// prefix "<N>" (sd-daemon(3)) and carries no timestamp (journald adds one).
//
// In quadtrackd's main: parse --log-level with parse_log_level()
// (a bad value: print the error, exit 64), then setup_logging() before any
// other component logs; shutdown_logging() at exit flushes. On the flight
// thread use RateLimitedWarning for anything that can repeat every tick.
#pragma once

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "quadtrack/common/clock.hpp"

namespace quadtrack::daemon {

// "trace" | "debug" | "info" | "warn" | "error" -> level; false with `error`
// ("--log-level: 'x' is not one of trace, debug, info, warn, error") otherwise.
bool parse_log_level(std::string_view text, spdlog::level::level_enum& level, std::string& error);

struct LoggingOptions {
  spdlog::level::level_enum level = spdlog::level::info;
  bool journal = false;  // priority prefixes; see journal_from_environment()
  std::size_t queue_messages = 8192;
};

// True when stderr is the journal: JOURNAL_STREAM is set (systemd sets it
// for services whose stderr goes to the journal).
bool journal_from_environment();

// The line format: "<N>[name] message" for the journal, else a timestamped line.
std::unique_ptr<spdlog::formatter> make_log_formatter(bool journal);

// Installs the asynchronous default logger (name "quadtrackd").
void setup_logging(const LoggingOptions& options);
void shutdown_logging();  // flushes and stops the writer thread

// A warning that may recur often (every tick, every datagram): logs at most
// once per `interval`, and says how many were suppressed since the last one
// ("... (37 more suppressed in 5.0 s)"). Not thread-safe: one per call site
// and thread. warn() allocates nothing when it suppresses; when it logs, the
// async logger copies the message.
class RateLimitedWarning {
 public:
  explicit RateLimitedWarning(Duration interval, std::shared_ptr<spdlog::logger> logger = nullptr);

  // Returns true if this call logged.
  template <typename... Args>
  bool warn(TimePoint now, spdlog::format_string_t<Args...> format, Args&&... args) {
    if (!due(now)) return false;
    char text[512];
    const auto result =
        fmt::format_to_n(text, sizeof text - 1, format, std::forward<Args>(args)...);
    const std::size_t n = result.size < sizeof text - 1 ? result.size : sizeof text - 1;
    emit(std::string_view(text, n));
    return true;
  }
  std::uint64_t suppressed_total() const noexcept { return suppressed_total_; }

 private:
  bool due(TimePoint now) noexcept;
  void emit(std::string_view text);

  Duration interval_;
  std::shared_ptr<spdlog::logger> logger_;
  bool logged_once_ = false;
  TimePoint last_{};
  TimePoint since_{};
  std::uint64_t suppressed_ = 0;  // since the last one logged
  std::uint64_t suppressed_reported_ = 0;
  std::uint64_t suppressed_total_ = 0;
};

}  // namespace quadtrack::daemon
