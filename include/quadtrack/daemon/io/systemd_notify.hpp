// The systemd service-manager notifications of quadtrackd (Type=notify),
// through libsystemd's sd_notify: READY=1 once config is valid and sockets
// are bound, WATCHDOG=1 only while the control loop makes progress, STATUS=
// a one-line health summary, STOPPING=1 at shutdown. Without NOTIFY_SOCKET
// (not started by systemd) every call does nothing.
//
// In quadtrackd: main sends ready() once the sockets are bound and the
// threads run, and stopping() when the shutdown begins; the service thread
// (never the flight thread: sd_notify is a syscall) calls
// watchdog_if_progress(flight-loop ticks) every watchdog_interval() (half of
// WatchdogSec) and status(format_summary()) every second or on a new state.
#pragma once

#include <chrono>
#include <cstdint>

namespace quadtrack::daemon {

class SystemdNotifier {
 public:
  SystemdNotifier();

  bool enabled() const noexcept { return enabled_; }  // NOTIFY_SOCKET was set at construction
  // Half the WatchdogSec systemd asked for (WATCHDOG_USEC), or 0 without a watchdog.
  std::chrono::microseconds watchdog_interval() const noexcept { return watchdog_interval_; }

  bool ready() noexcept;
  bool stopping() noexcept;
  bool status(const char* line) noexcept;  // STATUS=<line> (newlines become spaces)
  bool watchdog() noexcept;                // WATCHDOG=1 unconditionally
  // WATCHDOG=1 only if `progress` (e.g. the loop's tick count) moved since the
  // last call: a stuck control loop stops feeding the watchdog and systemd restarts it.
  bool watchdog_if_progress(std::uint64_t progress) noexcept;

 private:
  bool notify(const char* message) noexcept;
  bool enabled_ = false;
  std::chrono::microseconds watchdog_interval_{0};
  std::uint64_t last_progress_ = 0;
  bool has_progress_ = false;
};

}  // namespace quadtrack::daemon
