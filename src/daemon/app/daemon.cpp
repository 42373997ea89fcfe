#include "quadtrack/daemon/app/daemon.hpp"

#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>
#include <thread>

#include "flight_thread.hpp"
#include "quadtrack/common/process_signals.hpp"
#include "quadtrack/common/thread_name.hpp"
#include "quadtrack/daemon/io/systemd_notify.hpp"
#include "request_relay.hpp"
#include "service_thread.hpp"

namespace quadtrack::daemon {

namespace {

// Applies the configured real-time settings to the calling thread; returns
// what was granted (and what was refused, with the reason), for logs and status.
std::string apply_realtime(const RealtimeSettings& rt) {
  std::string granted;
  const auto add = [&granted](const std::string& part) {
    if (!granted.empty()) granted += ", ";
    granted += part;
  };
  if (rt.sched_fifo_priority > 0) {
    sched_param param{};
    param.sched_priority = rt.sched_fifo_priority;
    const int error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
    add(error == 0 ? "SCHED_FIFO " + std::to_string(rt.sched_fifo_priority)
                   : "SCHED_FIFO refused (" + std::string(std::strerror(error)) + ")");
  }
  if (rt.mlockall) {
    add(::mlockall(MCL_CURRENT | MCL_FUTURE) == 0
            ? std::string("mlockall")
            : "mlockall refused (" + std::string(std::strerror(errno)) + ")");
  }
  if (rt.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(rt.cpu, &set);
    const int error = pthread_setaffinity_np(pthread_self(), sizeof set, &set);
    add(error == 0 ? "cpu " + std::to_string(rt.cpu)
                   : "cpu " + std::to_string(rt.cpu) + " refused (" + std::strerror(error) + ")");
  }
  return granted.empty() ? "none requested" : granted;
}

// One line at exit with what each link rejected and lost (tools/scenarios reads it).
void log_link_counters(const ardrone::SessionStatus& session, const mocap::ClientCounters& m,
                       const FlightLoopCounters& loop) {
  const ardrone::SessionCounters& n = session.counters;
  const auto errors = [&n](ardrone::SessionError e) {
    return n.errors_by_kind[static_cast<std::size_t>(e)];
  };
  spdlog::info(
      "links: navdata accepted={} rejected={} foreign={} stale={} missing={} reconnects={} "
      "drone_restarted={} link_lost={} at_datagrams={} at_commands={} send_errors={}; "
      "mocap poses={} rejected={} rejected_source={} udp_foreign={} rejected_pose={} udp_lost={} "
      "udp_out_of_order={} udp_jumps={} late_reports={} reconnects={} refused_jump={} "
      "relocations={}",
      n.navdata.accepted, n.navdata.rejected_total(), n.navdata_foreign, n.navdata_stale,
      n.navdata_missing, n.reconnects, errors(ardrone::SessionError::kDroneRestarted),
      errors(ardrone::SessionError::kLinkLost), n.at_datagrams_sent, n.at_commands_sent,
      n.send_errors, m.poses, m.rejected.total(), m.rejected_source, m.udp_foreign, m.rejected_pose,
      m.udp_lost, m.udp_out_of_order, m.udp_jumps, m.late_reports, m.reconnects, loop.poses_refused,
      loop.pose_relocations);
}

}  // namespace

// quadtrackd's parts, each owning one thing: the flight thread (sockets,
// timers, the flight core), the service thread (control socket, watchdog,
// telemetry), the requests between them, and what they share; main (run())
// owns start-up, signals and the exit.
struct Daemon::Impl {
  DaemonSettings settings;
  DaemonOptions options;
  SystemdNotifier notifier;  // READY=1 and STOPPING=1 from main, the rest from the service thread
  RequestRelay relay;
  FlightShared shared;
  FlightThread flight;
  ServiceThread service;

  Impl(DaemonSettings s, DaemonOptions o)
      : settings(std::move(s)),
        options(std::move(o)),
        flight(settings, options.record_path, idle_period(notifier), relay, shared),
        service(settings, notifier, relay, flight, shared) {}

  // The slow idle deadline, shorter under a short systemd watchdog: progress
  // (ticks) must show within each watchdog interval, idle or not.
  static Duration idle_period(const SystemdNotifier& notifier) {
    const Duration watchdog = notifier.watchdog_interval();
    return watchdog > Duration::zero() ? std::min<Duration>(kIdleDeadline, watchdog / 2)
                                       : kIdleDeadline;
  }
};

Daemon::Daemon(DaemonSettings settings, DaemonOptions options)
    : impl_(std::make_unique<Impl>(std::move(settings), std::move(options))) {}

Daemon::~Daemon() = default;

int Daemon::run() {
  Impl& d = *impl_;
  // Signals go to main only: block them before any thread starts (main()
  // did already, before the logger's thread; this keeps run() safe alone).
  block_process_signals();

  try {
    d.flight.start();
  } catch (const std::system_error& error) {
    spdlog::error("cannot open the drone or mocap sockets: {}", error.what());
    return kExitUnavailable;
  }
  try {
    d.service.start_socket();
  } catch (const std::exception& error) {
    spdlog::error("cannot serve the control socket {}: {}", d.settings.control.path, error.what());
    return kExitUnavailable;
  }
  d.flight.publish_status();
  std::thread service([&d] {
    name_this_thread("qt-service");
    d.service.run();
  });
  std::thread flight([&d] {
    name_this_thread("qt-flight");
    const std::string granted = apply_realtime(d.settings.realtime);
    spdlog::info("flight thread real-time: {}", granted);
    d.flight.run(granted);
  });
  spdlog::info("quadtrackd {} running: config {}, drone {}:{}, mocap {}, missions {}, socket {}{}",
               d.options.version, d.options.config_path, d.settings.session.host,
               d.settings.session.at_port, d.settings.mocap.subscriptions.front().tracker,
               d.flight.loop().mission_count(), d.settings.control.path,
               d.settings.autostart ? ", autostart" : "");
  // Config valid, sockets bound, threads running.
  d.notifier.ready();
  const int code = wait_for_exit(d);
  if (!d.shared.shutdown.load()) d.notifier.stopping();  // exit_when_landed, or the shutdown timeout
  d.flight.stop();
  flight.join();
  // The final figures (the flight thread has stopped): the session's counters
  // include its last REF + hover PCMD, and the pcap holds every datagram.
  d.flight.finish();
  d.service.stop();
  service.join();
  log_exit(d);
  return code;
}

// Main: signals until the flight thread says it may exit (landed after a
// stop signal, or daemon.exit_when_landed), or the shutdown timeout.
int Daemon::wait_for_exit(Impl& d) {
  TimePoint shutdown_deadline{};
  while (!d.shared.exit_now.load()) {
    const auto sig = wait_process_signal(std::chrono::milliseconds(100));
    const bool airborne = d.shared.airborne.load();
    if (sig && sig->action == SignalAction::kIgnore) {
      spdlog::warn("{}: ignored ({})", sig->name, airborne ? "flying on" : "on the ground");
    } else if (sig && !d.shared.shutdown.load()) {
      d.shared.shutdown.store(true);
      d.notifier.stopping();
      shutdown_deadline = Clock::now() + from_seconds(d.settings.shutdown_timeout_s);
      spdlog::info("{}: {}", sig->name, airborne ? "landing before exit" : "exiting");
    } else if (sig) {
      spdlog::info("{}: already stopping", sig->name);
    }
    if (d.shared.shutdown.load() && Clock::now() > shutdown_deadline) {
      spdlog::error("still airborne {:.0f} s after the stop signal: exiting anyway",
                    d.settings.shutdown_timeout_s);
      return kExitShutdownTimeout;
    }
  }
  return kExitOk;
}

// The lines at exit (tools/scenarios and the tests read them).
void Daemon::log_exit(Impl& d) {
  const DaemonStatus s = d.shared.status.load();
  spdlog::info(
      "quadtrackd exits ({}): {} ticks, {} poses, {} deadline misses; latency p50/p99/max "
      "{:.0f}/{:.0f}/{:.0f} us, jitter p50/p99/max {:.0f}/{:.0f}/{:.0f} us, compute "
      "p50/p99/max {:.0f}/{:.0f}/{:.0f} us",
      s.state, s.ticks, s.poses, s.deadline_misses, s.latency_us_p50, s.latency_us_p99,
      s.latency_us_max, s.jitter_us_p50, s.jitter_us_p99, s.jitter_us_max, s.compute_us_p50,
      s.compute_us_p99, s.compute_us_max);
  const PcapRecorder* recorder = d.flight.recorder();
  spdlog::info("datagrams: at_datagrams={} send_errors={} mocap_datagrams={}{}", s.at_datagrams,
               s.send_errors, s.mocap_datagrams,
               recorder ? fmt::format(" pcap_records={} pcap_dropped={} pcap={}", s.pcap_records,
                                      s.pcap_dropped, recorder->path())
                        : std::string());
  ardrone::SessionStatus session = d.flight.session();
  session.counters.navdata_foreign = d.flight.navdata_foreign();
  log_link_counters(session, d.flight.mocap().counters(), d.flight.loop().counters());
  const ControlSocketCounters c = d.service.counters();
  spdlog::info(
      "control socket: accepted={} requests={} bad_requests={} oversized={} refused={} "
      "evicted={} idle_closed={} urgent_requests={} urgent_refused={}",
      c.accepted, c.requests, c.bad_requests, c.oversized, c.refused, c.evicted, c.idle_closed,
      c.urgent_requests, c.urgent_refused);
}

}  // namespace quadtrack::daemon
