// quadtrackd's flight thread: one io_context with the drone's sockets, the
// VRPN client and two timers (the flight loop's deadline, the session's
// keep-alive) around the FlightCore (flight_core.hpp), which decides every
// tick. This part only carries its answers out: it feeds it each datagram
// and pose with its time, sends what it returns, arms the timers where it
// says, and records (flight log, --record pcap), counts and reports what
// each tick did. After start-up nothing here allocates, locks or logs
// synchronously.
#pragma once

#include <asio/io_context.hpp>
#include <asio/steady_timer.hpp>
#include <atomic>
#include <memory>
#include <optional>

#include "flight_reports.hpp"
#include "quadtrack/ardrone/session/session_sockets.hpp"
#include "quadtrack/common/datagram_tap.hpp"
#include "quadtrack/common/latest_value.hpp"
#include "quadtrack/daemon/daemon_settings.hpp"
#include "quadtrack/daemon/flight_core.hpp"
#include "quadtrack/daemon/io/daemon_status.hpp"
#include "quadtrack/daemon/io/flight_log.hpp"
#include "quadtrack/daemon/io/pcap_recorder.hpp"
#include "quadtrack/daemon/io/timing_stats.hpp"
#include "quadtrack/mocap/client/vrpn_client.hpp"
#include "request_relay.hpp"

namespace quadtrack::daemon {

// What the flight thread shares with the others.
struct FlightShared {
  LatestValue<DaemonStatus> status;  // flight -> service, main
  std::atomic<bool> shutdown{false};  // main -> flight: land, then may exit
  std::atomic<bool> exit_now{false};  // flight -> main
  std::atomic<bool> airborne{false};
  std::atomic<std::uint64_t> progress{0};  // flight-loop ticks, for the systemd watchdog
};

class FlightThread {
 public:
  // `idle_period`: the slow idle deadline (shorter under a short systemd
  // watchdog). Throws PcapRecorderError if `record_path` cannot be written.
  FlightThread(const DaemonSettings& settings, const std::string& record_path,
               Duration idle_period, RequestRelay& relay, FlightShared& shared);

  // Binds the sockets and starts connecting (throws std::system_error).
  void start();
  // On the thread: runs until stop(); `realtime` is what was granted, for the status.
  void run(const std::string& realtime);
  // Any thread: the last REF + hover PCMD, then the thread's run() returns.
  void stop();
  // After run() returned: the final status, and the recorder drained.
  void finish();

  void publish_status();
  const FlightLoop& loop() const { return core_.loop(); }
  const ardrone::SessionStatus& session() const { return core_.session(); }
  std::uint64_t navdata_foreign() const { return sockets_.foreign(); }
  const mocap::VrpnClient& mocap() const { return *mocap_; }
  const PcapRecorder* recorder() const { return recorder_.get(); }

 private:
  // Every datagram of the session and of the VRPN client passes here before
  // it is handled: the deadline ticks due before its time run first (asio
  // would otherwise run a ready socket before an expired timer, by the
  // timer's latency), so that the order of the ticks follows from the
  // datagrams' times alone and a replay of the --record capture reproduces
  // it (quadtrack-replay). Then the recorder, with --record.
  class InputOrder final : public DatagramTap {
   public:
    InputOrder(FlightThread& thread, bool outgoing_too) : t_(thread), outgoing_too_(outgoing_too) {}
    void on_datagram(const TapRecord& record) noexcept override;

   private:
    FlightThread& t_;
    bool outgoing_too_;  // the session's own sends are its ticks, not inputs
  };

  void tick(TickCause cause, const mocap::TrackedPose* pose);
  void after_tick(TimePoint start, TimePoint sent, const mocap::TrackedPose* pose);
  void keepalive();
  TimePoint send_session();
  void arm_deadline_timer();
  void arm_keepalive_timer();
  void record_flight_edges(const FlightLoopOutput& out);

  const DaemonSettings& settings_;
  TimePoint start_time_ = Clock::now();
  RequestRelay& relay_;
  FlightShared& shared_;
  asio::io_context io_;
  // --record: declared before the socket owners that report to it, so it outlives them.
  std::unique_ptr<PcapRecorder> recorder_;
  InputOrder session_order_{*this, false};
  InputOrder mocap_order_{*this, true};
  FlightCore core_;
  ardrone::SessionSockets sockets_;
  std::optional<mocap::VrpnClient> mocap_;
  asio::steady_timer deadline_timer_{io_};
  asio::steady_timer keepalive_timer_{io_};
  bool stopped_ = false;  // no more ticks (what stopping sends is no input)
  Duration status_period_;
  FlightLog flight_log_;  // its writer thread does the file I/O
  ardrone::SessionOutput session_out_;
  ardrone::SessionChangeLog change_log_;
  FlightReports reports_;

  // Flight thread only.
  SupervisorRequest request_ = SupervisorRequest::kNone;  // the tick's operator request
  std::uint64_t request_id_ = 0;
  TimingStats latency_us_, jitter_us_, compute_us_;
  std::uint64_t commands_sent_ = 0;
  std::uint64_t poses_ = 0;
  std::uint64_t airborne_ticks_ = 0;  // = flight-log rows written + dropped
  TimePoint last_publish_{};
  char realtime_[96] = {};
};

}  // namespace quadtrack::daemon
