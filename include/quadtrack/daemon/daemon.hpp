// quadtrackd assembled: the flight thread (one io_context with the AR.Drone
// session, the VRPN client and the flight loop, ticked by every pose and by a
// deadline timer when poses stop), the service thread (control socket), and
// main, which waits for signals. See docs/architecture.md.
#pragma once

#include <memory>
#include <string>

#include "quadtrack/daemon/daemon_settings.hpp"

namespace quadtrack::daemon {

struct DaemonOptions {
  std::string record_path;  // --record FILE.pcap ("" = none)
  std::string version;      // for the start-up line
  std::string config_path;  // for the start-up line
};

inline constexpr int kExitOk = 0;
inline constexpr int kExitUnavailable = 69;      // EX_UNAVAILABLE: a socket could not be bound
inline constexpr int kExitSoftware = 70;         // EX_SOFTWARE
inline constexpr int kExitCantCreate = 73;       // EX_CANTCREAT: the --record file
inline constexpr int kExitShutdownTimeout = 75;  // EX_TEMPFAIL: still airborne at the deadline

class Daemon {
 public:
  Daemon(DaemonSettings settings, DaemonOptions options);
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // Runs until SIGTERM/SIGINT (landing first if airborne) or, with
  // daemon.exit_when_landed, until landed after a flight. Returns the exit code.
  int run();

 private:
  struct Impl;
  static int wait_for_exit(Impl& d);
  static void log_exit(Impl& d);
  std::unique_ptr<Impl> impl_;
};

}  // namespace quadtrack::daemon
