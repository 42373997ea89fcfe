// quadtrackd's service thread: the control socket (operator requests go to
// the flight thread through the RequestRelay; status from the latest
// snapshot), and every 100 ms systemd's WATCHDOG=1 (only while the flight
// loop ticks) and STATUS=, the mocap warnings (mocap_watch.hpp), and live
// telemetry. It never blocks the flight thread.
#pragma once

#include <asio/io_context.hpp>
#include <asio/steady_timer.hpp>
#include <optional>
#include <string>

#include "flight_thread.hpp"
#include "quadtrack/daemon/io/control_socket.hpp"
#include "quadtrack/daemon/io/systemd_notify.hpp"
#include "quadtrack/daemon/io/telemetry.hpp"
#include "quadtrack/daemon/mocap_watch.hpp"

namespace quadtrack::daemon {

class ServiceThread {
 public:
  ServiceThread(const DaemonSettings& settings, SystemdNotifier& notifier, RequestRelay& relay,
                FlightThread& flight, FlightShared& shared);

  // Binds the control socket (throws ControlSocketError / std::system_error).
  void start_socket();
  // On the thread: housekeeping and requests until stop().
  void run();
  // Any thread: run() returns.
  void stop();
  ControlSocketCounters counters() const { return control_->counters(); }

 private:
  std::string handle(const OperatorRequest& request);
  std::string unknown_mission(const char* name) const;
  void schedule(TimePoint from);
  void housekeeping();
  void watch_mocap(TimePoint now);

  const DaemonSettings& settings_;
  SystemdNotifier& notifier_;
  RequestRelay& relay_;
  FlightThread& flight_;
  FlightShared& shared_;
  asio::io_context io_;
  std::optional<ControlSocket> control_;
  std::optional<TelemetrySender> telemetry_;
  MocapWatch mocap_watch_;
  asio::steady_timer timer_{io_};
  Duration period_;
  TimePoint next_watchdog_{}, next_status_line_{};
  char status_state_[sizeof(DaemonStatus::state)] = {};  // in the last STATUS= line
};

}  // namespace quadtrack::daemon
