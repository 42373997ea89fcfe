#include "quadtrack/daemon/daemon.hpp"

#include <pthread.h>
#include <sched.h>
#include <spdlog/spdlog.h>
#include <sys/mman.h>

#include <algorithm>
#include <asio/executor_work_guard.hpp>
#include <asio/io_context.hpp>
#include <asio/post.hpp>
#include <asio/steady_timer.hpp>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <system_error>
#include <thread>

#include "quadtrack/ardrone/session/session.hpp"
#include "quadtrack/common/datagram_tap.hpp"
#include "quadtrack/common/latest_value.hpp"
#include "quadtrack/common/process_signals.hpp"
#include "quadtrack/control/mission.hpp"
#include "quadtrack/daemon/flight_loop.hpp"
#include "quadtrack/daemon/io/control_protocol.hpp"
#include "quadtrack/daemon/io/control_socket.hpp"
#include "quadtrack/daemon/io/daemon_status.hpp"
#include "quadtrack/daemon/io/flight_log.hpp"
#include "quadtrack/daemon/io/pcap_recorder.hpp"
#include "quadtrack/daemon/io/systemd_notify.hpp"
#include "quadtrack/daemon/io/telemetry.hpp"
#include "quadtrack/daemon/io/timing_stats.hpp"
#include "quadtrack/daemon/mocap_watch.hpp"
#include "quadtrack/daemon/reason_text.hpp"
#include "quadtrack/mocap/client/vrpn_client.hpp"

namespace quadtrack::daemon {

namespace {

double to_us(Duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

// The flight thread publishes its status this often (and at each transition);
// faster when telemetry asks for more.
constexpr Duration kStatusPeriod = std::chrono::milliseconds(100);
// The service thread's housekeeping: watchdog, STATUS=, mocap warnings.
constexpr Duration kServicePeriod = std::chrono::milliseconds(100);
constexpr Duration kStatusLinePeriod = std::chrono::seconds(1);  // STATUS= at most this often
constexpr Duration kRefusalLogPeriod =
    std::chrono::seconds(1);  // jump-gate lines at most this often

// An operator request on its way from the service thread to the flight thread.
struct RequestSlot {
  std::uint64_t id = 0;
  SupervisorRequest request = SupervisorRequest::kNone;
  int mission = -1;
};

// The supervisor's verdict on request `id`, on its way back (the reason in
// the operator's words, reason_text.hpp).
struct RequestVerdict {
  std::uint64_t id = 0;
  Verdict verdict = Verdict::kAccepted;
  char reason[400] = {};  // with a frame check's line, what it found
};

// How often "autostart waiting: ..." may repeat while the reason stays the same.
constexpr Duration kAutostartWaitLogPeriod = std::chrono::seconds(10);

// How long the service thread waits for a verdict: a tick is 10 ms (100 ms
// idle on the ground), so only a stalled flight thread takes this long.
constexpr Duration kVerdictWait = std::chrono::seconds(1);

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

SupervisorRequest supervisor_request(OperatorCommand command) {
  switch (command) {
    case OperatorCommand::kTakeoff:
      return SupervisorRequest::kTakeoff;
    case OperatorCommand::kLand:
      return SupervisorRequest::kLand;
    case OperatorCommand::kHold:
      return SupervisorRequest::kHold;
    case OperatorCommand::kMission:
      return SupervisorRequest::kMission;
    case OperatorCommand::kEmergency:
      return SupervisorRequest::kEmergency;
    case OperatorCommand::kReset:
      return SupervisorRequest::kReset;
    case OperatorCommand::kStatus:
      break;
  }
  return SupervisorRequest::kNone;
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

struct Daemon::Impl {
  DaemonSettings settings;
  DaemonOptions options;
  TimePoint start_time = Clock::now();

  asio::io_context flight_io;
  // --record: declared before the socket owners that report to it, so it outlives them.
  std::unique_ptr<PcapRecorder> recorder;
  // Every datagram the session receives, and every one the VRPN client
  // receives or sends, passes here before it is handled: the deadline ticks
  // due before its time run first (asio would otherwise run a ready socket
  // before an expired timer, by the timer's latency), so that the order of
  // the flight loop's ticks follows from the datagrams' times alone and a
  // replay of the --record capture reproduces it (quadtrack-replay). Then
  // the recorder, with --record.
  class InputOrder final : public DatagramTap {
   public:
    InputOrder(Impl& daemon, bool outgoing_too) : d_(daemon), outgoing_too_(outgoing_too) {}
    void on_datagram(const TapRecord& record) noexcept override {
      // The first deadline counts from the session's first datagram (its
      // start), a time the capture shows.
      if (!outgoing_too_ && !d_.deadline_armed) d_.arm_deadline(record.time);
      if (outgoing_too_ || record.direction == TapDirection::kIn) {
        while (d_.deadline_armed && d_.deadline_at < record.time)
          d_.tick(TickCause::kDeadline, nullptr);
      }
      if (d_.recorder) d_.recorder->on_datagram(record);
    }

   private:
    Impl& d_;
    bool outgoing_too_;  // the session's own sends are its ticks, not inputs
  };
  // Before the socket owners that report to them, so they outlive them.
  InputOrder session_order{*this, false};
  InputOrder mocap_order{*this, true};
  std::optional<ardrone::Session> session;
  std::optional<mocap::VrpnClient> mocap;
  std::unique_ptr<FlightLoop> loop;
  asio::steady_timer deadline{flight_io};
  Duration deadline_period{};
  Duration idle_period = kIdleDeadline;  // shorter under a short systemd watchdog
  Duration status_period = kStatusPeriod;
  TimePoint deadline_at{};  // the armed deadline
  bool deadline_armed = false;
  bool idle_wait = false;  // the deadline armed last is the slow idle one

  FlightLog flight_log;  // its writer thread does the file I/O

  asio::io_context service_io;
  std::optional<ControlSocket> control;
  // Service thread (READY=1 and STOPPING=1 come from main, before and after it).
  SystemdNotifier notifier;
  std::optional<TelemetrySender> telemetry;
  MocapWatch mocap_watch;
  asio::steady_timer service_timer{service_io};
  Duration service_period = kServicePeriod;
  TimePoint next_watchdog{}, next_status_line{};
  char status_state[sizeof(DaemonStatus::state)] = {};  // in the last STATUS= line

  // Flight thread only.
  ardrone::SessionStatus session_status;
  FlightLoopInput in;
  FlightLoopOutput out;
  TimingStats latency_us, jitter_us, compute_us;
  std::uint64_t request_seen = 0;
  std::uint64_t commands_sent = 0;
  std::uint64_t poses = 0;
  double mission_sum_d2 = 0, mission_max_d = 0;  // over the ticks flown on the mission
  std::uint64_t mission_ticks = 0;
  std::uint64_t poses_refused_logged = 0;  // the jump gate's count at its last log line
  TimePoint last_refusal_log{};
  std::uint64_t airborne_ticks = 0;  // = flight-log rows written + dropped
  TimePoint last_publish{};
  char reason[96] = {};
  char follow_reason[64] = {};  // the follow mission's last event
  TransitionReason autostart_wait_logged = TransitionReason::kNone;
  TimePoint last_autostart_wait_log{};
  char realtime[96] = {};

  // Across threads.
  LatestValue<RequestSlot> requests;     // service -> flight (one writer: the service thread)
  LatestValue<RequestVerdict> verdicts;  // flight -> service (one writer: the flight thread)
  std::uint64_t request_counter = 0;     // writer side
  LatestValue<DaemonStatus> status;      // flight -> service
  std::atomic<bool> shutdown{false};
  std::atomic<bool> exit_now{false};
  std::atomic<bool> airborne{false};
  std::atomic<std::uint64_t> progress{0};  // flight-loop ticks, for the systemd watchdog

  Impl(DaemonSettings s, DaemonOptions o)
      : settings(std::move(s)),
        options(std::move(o)),
        flight_log(settings.flight_log),
        mocap_watch(settings.mocap,
                    MocapWatchSettings{std::chrono::seconds(2),
                                       static_cast<std::uint64_t>(settings.warn_mocap_attempts),
                                       std::chrono::seconds(10)}) {
    deadline_period = settings.flight_loop().deadline_period();
    loop = make_flight_loop(settings, start_time);
    session.emplace(flight_io, settings.session);
    mocap.emplace(flight_io, settings.mocap);
    if (!options.record_path.empty()) {
      recorder = std::make_unique<PcapRecorder>(options.record_path);  // throws, naming the file
    }
    session->set_tap(&session_order);
    mocap->set_tap(&mocap_order);
    mocap->on_pose([this](std::size_t index, const mocap::TrackedPose& pose) {
      if (index == 0) {
        tick(TickCause::kPose, &pose);
      } else if (index <= kMaxExtraTrackers) {  // a follow target: for the next tick
        in.extra[index - 1] = pose;
        in.has_extra[index - 1] = true;
      }
    });
    control.emplace(service_io, settings.control,
                    [this](const OperatorRequest& request) { return handle(request); });
    telemetry.emplace(service_io, settings.telemetry);
    if (settings.telemetry.enabled)
      status_period = std::clamp<Duration>(from_seconds(1.0 / settings.telemetry.rate_hz),
                                           std::chrono::milliseconds(10), kStatusPeriod);
    const Duration watchdog = notifier.watchdog_interval();
    if (watchdog > Duration::zero()) {
      // Progress (ticks) must show within each watchdog interval, idle or not.
      idle_period = std::min<Duration>(kIdleDeadline, watchdog / 2);
      service_period = std::min<Duration>(kServicePeriod, watchdog / 2);
    }
  }

  // --- service thread: watchdog, STATUS=, telemetry, mocap warnings ---------
  void start_service() {
    telemetry->start([this] { return status.load(); });
    const TimePoint now = Clock::now();
    next_watchdog = now;
    next_status_line = now;
    schedule_service(now);
  }

  void schedule_service(TimePoint from) {
    service_timer.expires_at(from + service_period);
    service_timer.async_wait([this](const asio::error_code& error) {
      if (!error) service_tick();
    });
  }

  void service_tick() {
    const TimePoint now = Clock::now();
    const Duration watchdog = notifier.watchdog_interval();
    if (watchdog > Duration::zero() && now >= next_watchdog) {
      // Only while the control loop moves: a stuck flight thread gets restarted.
      notifier.watchdog_if_progress(progress.load(std::memory_order_relaxed));
      next_watchdog = now + watchdog;
    }
    const DaemonStatus s = status.load();
    if (notifier.enabled() &&
        (now >= next_status_line || std::strncmp(s.state, status_state, sizeof s.state) != 0)) {
      char line[256];
      format_summary(s, line, sizeof line);
      notifier.status(line);
      std::memcpy(status_state, s.state, sizeof s.state);
      next_status_line = now + kStatusLinePeriod;
    }
    watch_mocap(now);
    schedule_service(now);
  }

  void watch_mocap(TimePoint now) {
    const mocap::PoseStatus pose = mocap->status(0, now);
    const mocap::IgnoredTrackers ignored = mocap->ignored_trackers();
    MocapWatchInput w;
    w.now = now;
    w.state = mocap->state();
    w.has_pose = pose.valid;
    w.pose_age_s = pose.age_s;
    w.attempts = connection_attempts(mocap->counters());
    w.ignored = &ignored;
    std::string no_report, unreachable;
    mocap_watch.update(w, no_report, unreachable);
    if (!no_report.empty()) spdlog::warn("{}", no_report);
    if (!unreachable.empty()) spdlog::warn("{}", unreachable);
  }

  // Service thread: one request from the control socket. Flight requests go
  // to the flight thread, and the reply is the supervisor's verdict on them
  // (accepted, or refused with its reason), not just that they arrived; status
  // answers from the latest snapshot.
  std::string handle(const OperatorRequest& request) {
    if (request.command == OperatorCommand::kStatus) return reply_ok(status.load());
    int mission = -1;
    if (request.command == OperatorCommand::kMission) {
      mission = loop->find_mission(request.mission);  // names are fixed after start-up
      if (mission < 0) return reply_error(unknown_mission(request.mission));
    }
    const std::uint64_t id = push_request(supervisor_request(request.command), mission);
    // One request at a time (this thread waits), so none overwrites another unheard.
    const TimePoint until = Clock::now() + kVerdictWait;
    RequestVerdict v;
    while (Clock::now() < until) {
      if (verdicts.load(v) && v.id == id)
        return reply_verdict(v.verdict, std::string_view(v.reason, ::strnlen(v.reason, sizeof v.reason)));
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return reply_error("no verdict from the flight loop within 1 s (is it stalled?)");
  }

  // "unknown mission 'x' (missions: square, figure8)": the names that exist.
  std::string unknown_mission(const char* name) const {
    std::string text = "unknown mission '";
    text.append(name, ::strnlen(name, sizeof(OperatorRequest::mission)));
    text += "' (missions: ";
    for (std::size_t i = 0; i < loop->mission_count(); ++i) {
      if (i > 0) text += ", ";
      text += loop->mission_name(i);
    }
    return text + ")";
  }

  // The one place a command leaves: the AT datagram is sent at once and its
  // send time returned (Session::send_now).
  TimePoint send_command(const ardrone::SessionCommand& command) {
    return session->send_now(command);
  }

  void arm_deadline(TimePoint from) {
    idle_wait = idle_deadline(out, session_status);
    deadline_armed = true;
    deadline_at = from + (idle_wait ? idle_period : deadline_period);
    deadline.expires_at(deadline_at);
    deadline.async_wait([this, at = deadline_at](const asio::error_code& error) {
      // A timer re-armed after it had expired still runs its old handler: skip that.
      if (!error && at == deadline_at) tick(TickCause::kDeadline, nullptr);
    });
  }

  void tick(TickCause cause, const mocap::TrackedPose* pose) {
    const TimePoint start = Clock::now();
    session_status = session->status();
    // The tick's time is the pose's receive time (or the deadline itself), not
    // when this handler ran, so a replay of the --record capture computes the
    // same commands (quadtrack-replay); `started` keeps the real timing figures.
    in.now = pose != nullptr ? pose->receive_time : deadline_at;
    in.started = start;
    in.cause = cause;
    in.has_pose = pose != nullptr;
    if (pose != nullptr) {
      in.pose = *pose;
      ++poses;
    }
    in.session = &session_status;
    in.request = SupervisorRequest::kNone;
    in.mission = -1;
    RequestSlot r;
    if (requests.load(r) && r.id != request_seen) {
      request_seen = r.id;
      in.request = r.request;
      in.mission = r.mission;
    }
    in.shutdown = shutdown.load(std::memory_order_relaxed);
    in.after_idle_wait = idle_wait;

    loop->update(in, out);
    in.has_extra.fill(false);
    if (out.frame_event) {
      if (out.frame.probe == ProbeState::kPassed)
        spdlog::info("frame check: {}", out.frame_message);
      else
        spdlog::warn("frame check: {}", out.frame_message);
    }
    report_pose_gate();
    if (out.follow) report_follow();
    if (out.control.mismatch.warn) report_mismatch();
    if (out.flight_request != ardrone::FlightRequest::kNone) session->request(out.flight_request);
    const TimePoint sent = send_command(out.command);
    if (sent != TimePoint{}) ++commands_sent;  // a datagram left (none while not flying it)

    const double compute = to_us(Clock::now() - start);
    // A latency only where a command left (send_now sends nothing unless the
    // drone flies under command; TimePoint{} then).
    const bool timed = pose != nullptr && sent != TimePoint{};
    const double latency = timed ? to_us(sent - pose->receive_time) : std::nan("");
    compute_us.add(compute);
    if (timed) latency_us.add(latency);
    if (out.interval_s > 0 && !in.after_idle_wait) jitter_us.add(out.jitter_s * 1e6);
    if (out.control.mode == control::ControlMode::kMission) {
      mission_sum_d2 += out.control.d_m * out.control.d_m;
      mission_max_d = std::max(mission_max_d, out.control.d_m);
      ++mission_ticks;
    }
    if (out.result == SupervisorResult::kTransition) {
      report_transition();
      record_flight_edges();
    }
    if (out.airborne) {
      ++airborne_ticks;
      log_row(out.now, latency, compute);
    }
    if (out.supervisor.autostart_waiting != TransitionReason::kNone) report_autostart_wait();
    if (in.request != SupervisorRequest::kNone) {
      const SupervisorOutput& so = out.supervisor;
      RequestVerdict v;
      v.id = request_seen;
      TransitionReason why = TransitionReason::kNone;
      if (so.request_refused) {
        v.verdict = Verdict::kRefused;
        why = so.refused_because;
      } else if (so.request_pending || so.request_in_effect) {
        v.verdict = so.request_pending ? Verdict::kPending : Verdict::kInEffect;
        why = so.request_note;
      }
      if (v.verdict != Verdict::kAccepted)
        describe_reason(why, session_status, v.reason, sizeof v.reason);
      // A refused take-off on the frame check says what it found and how to fix it.
      if (so.request_refused && why == TransitionReason::kFrameGround && out.frame_message[0] != '\0')
        std::snprintf(v.reason, sizeof v.reason, "%s: %s", to_string(why), out.frame_message);
      verdicts.store(v);
      if (so.request_refused) {
        spdlog::warn("request {} refused: {}", to_string(in.request), v.reason);
      } else if (v.verdict != Verdict::kAccepted) {
        spdlog::info("request {} {}: {}", to_string(in.request), to_string(v.verdict), v.reason);
      } else if (out.result != SupervisorResult::kTransition) {
        // Accepted without a transition to show it (a mission during the
        // take-off, a land while landing): the journal says so too.
        spdlog::info("request {} accepted ({}{})", to_string(in.request),
                     to_string(out.supervisor.state),
                     out.supervisor.on_mission ? ", mission pending or running" : "");
      }
    }
    progress.store(loop->counters().ticks, std::memory_order_relaxed);
    if (start - last_publish >= status_period || out.result == SupervisorResult::kTransition) {
      publish_status();
      last_publish = start;
    }
    airborne.store(out.airborne, std::memory_order_relaxed);
    if ((in.shutdown && out.supervisor.may_exit) ||
        (settings.exit_when_landed && out.supervisor.flight_ended))
      exit_now.store(true);
    arm_deadline(out.now);
  }

  // Flight log: a file per flight, from take-off to landed (flushed on failsafe).
  void record_flight_edges() {
    const SupervisorState to = out.supervisor.state;
    const bool was_airborne = airborne.load(std::memory_order_relaxed);
    if (out.airborne && !was_airborne) flight_log.begin_flight(out.now, out.mission);
    if (!out.airborne && was_airborne) flight_log.end_flight();
    if (to == SupervisorState::kFailsafe) flight_log.flush();
  }

  void log_row(TimePoint t, double latency, double compute) {
    FlightLogRow row;
    row.record = out.control;
    row.time = t;
    set_text(row.state, to_string(out.supervisor.state));
    row.pose_age_ms = out.pose_age_s * 1e3;
    row.navdata_age_ms = out.navdata_age_s * 1e3;
    row.latency_us = latency;
    row.jitter_us = out.jitter_s * 1e6;
    row.compute_us = compute;
    row.battery_pct = out.battery_pct;
    flight_log.push(row);
  }

  void report_transition() {
    const SupervisorOutput& so = out.supervisor;
    std::snprintf(reason, sizeof reason, "%s -> %s: %s", to_string(so.from), to_string(so.state),
                  to_string(so.reason));
    spdlog::info("supervisor: {} (mission {}, d = {}, battery {})", reason, out.mission,
                 known(distance(), "{:.3f} m"), known(out.battery_pct, "{:.0f} %"));
    if (mission_ticks > 0 && !so.on_mission) {
      spdlog::info("mission summary: mission {} ticks={} rms_d_m={:.5f} max_d_m={:.5f}",
                   out.mission, mission_ticks,
                   std::sqrt(mission_sum_d2 / static_cast<double>(mission_ticks)), mission_max_d);
      mission_sum_d2 = mission_max_d = 0;
      mission_ticks = 0;
    }
  }

  // The estimator's jump gate: refused poses at most once a second (a
  // corrupted datagram every few seconds is news, a hundred a second is not),
  // a re-location always.
  void report_pose_gate() {
    const FlightLoopCounters& c = loop->counters();
    if (out.control.pose_result == estimation::MeasurementResult::kRelocated) {
      spdlog::warn(
          "mocap: re-located: poses out of reach of the old track agreed for "
          "control.estimator.jump_gate.relocate_s; estimate restarted at ({:.2f}, {:.2f}, {:.2f}) "
          "m ({} in all)",
          in.pose.position[0], in.pose.position[1], in.pose.position[2], c.pose_relocations);
    }
    if (c.poses_refused != poses_refused_logged && in.now - last_refusal_log >= kRefusalLogPeriod) {
      spdlog::warn("mocap: {} pose(s) refused as out of reach of the last accepted one ({} in all)",
                   c.poses_refused - poses_refused_logged, c.poses_refused);
      poses_refused_logged = c.poses_refused;
      last_refusal_log = in.now;
    }
  }

  // The drone responds off its model (control/mismatch_monitor.hpp): the
  // monitor says when (once, then at most every control.mismatch.repeat_s).
  void report_mismatch() {
    const control::MismatchStatus& m = out.control.mismatch;
    const char* path = flight_log.current_path();
    spdlog::warn(
        "model mismatch: the drone responds {:.2f}x as hard as model.* predicts (its gain, or "
        "delay the model lacks), for {:.1f} s; a stiff preset may oscillate: run "
        "`quadtrack-identify {}` on this flight (best an identify mission, "
        "config/identify.yaml) and fly with its snippet",
        m.gain_ratio, m.off_s, path != nullptr && path[0] != '\0' ? path : "FLIGHT.csv");
  }

  // Autostart would take off but may not: why, with the figures, when the
  // reason changes and then at most every kAutostartWaitLogPeriod.
  void report_autostart_wait() {
    const TransitionReason why = out.supervisor.autostart_waiting;
    if (why == autostart_wait_logged && out.now - last_autostart_wait_log < kAutostartWaitLogPeriod)
      return;
    autostart_wait_logged = why;
    last_autostart_wait_log = out.now;
    const SupervisorSettings& s = loop->supervisor().settings();
    char detail[128];
    describe_reason(why, session_status, detail, sizeof detail);
    switch (why) {
      case TransitionReason::kBatteryLow:
        spdlog::warn("autostart waiting: battery {:.0f} % < supervisor.battery_takeoff_pct {:.0f} %",
                     out.battery_pct, s.battery_takeoff_pct);
        break;
      case TransitionReason::kMocapStale:
        spdlog::warn("autostart waiting: {} (pose age {} > failsafe.mocap_stale_ms {:.0f})", detail,
                     std::isnan(out.pose_age_s) ? std::string("unknown: no pose yet")
                                                : fmt::format("{:.0f} ms", out.pose_age_s * 1e3),
                     s.mocap_stale_s * 1e3);
        break;
      case TransitionReason::kGeofence:
        spdlog::warn("autostart waiting: {} (position {:.2f}, {:.2f}, {:.2f} m)", detail,
                     in.pose.position[0], in.pose.position[1], in.pose.position[2]);
        break;
      default:
        spdlog::warn("autostart waiting: {}", detail);
        break;
    }
  }

  // A follow mission's events of this tick, each logged with its reason.
  void report_follow() {
    const control::FollowStatus& f = out.follow_status;
    for (int i = 0; i < f.event_count; ++i) {
      describe(f.events[static_cast<std::size_t>(i)], follow_reason, sizeof follow_reason);
      spdlog::info("follow: {} (target age {:.2f} s, speed {:.2f} m/s)", follow_reason,
                   f.target_age_s, f.target_speed_mps);
    }
  }

  // The distance to the target, unknown (NaN) before the first pose: the
  // controller's figure is then from its initial estimate, not the drone.
  double distance() const {
    return std::isnan(out.pose_age_s) ? std::numeric_limits<double>::quiet_NaN()
                                      : out.control.d_m;
  }

  // `value` formatted, or "unknown" (NaN) for log lines.
  static std::string known(double value, const char* format) {
    return std::isnan(value) ? std::string("unknown") : fmt::format(fmt::runtime(format), value);
  }

  void publish_status() {
    DaemonStatus s;
    set_text(s.state, shown_state(out.supervisor.state, session_status));
    set_text(s.mission, out.mission);
    set_text(s.reason, reason);
    set_text(s.realtime, realtime);
    const mocap::LinkState mocap_state = mocap->state();
    const bool fresh = out.pose_age_s * 1e3 <= settings.mocap.stale_ms;  // false for NaN
    if (mocap_state == mocap::LinkState::kLinked && !fresh) {
      // The server answers but the tracker is silent (or its poses stopped).
      const std::string& tracker = settings.mocap.subscriptions.front().tracker;
      set_text(s.mocap_link, (std::isnan(out.pose_age_s) ? "linked, no reports for "
                                                         : "linked, stale reports for ") +
                                 tracker);
    } else {
      set_text(s.mocap_link, mocap::to_string(mocap_state));
    }
    set_text(s.drone_link, session_status.degraded ? std::string_view("degraded")
                                                   : ardrone::to_string(session_status.link));
    s.uptime_s = seconds_since(start_time, Clock::now());
    s.d_m = distance();
    if (out.follow) {
      set_text(s.target_state, control::to_string(out.follow_status.state));
      set_text(s.target_reason, follow_reason);
      s.target_age_ms = out.follow_status.target_age_s * 1e3;
      s.target_speed_mps = out.follow_status.target_speed_mps;
    }
    s.battery_pct = out.battery_pct;
    s.pose_age_ms = out.pose_age_s * 1e3;
    s.navdata_age_ms = out.navdata_age_s * 1e3;
    s.latency_us_p50 = latency_us.percentile(50);
    s.latency_us_p99 = latency_us.percentile(99);
    s.latency_us_max = latency_us.max();
    s.jitter_us_p50 = jitter_us.percentile(50);
    s.jitter_us_p99 = jitter_us.percentile(99);
    s.jitter_us_max = jitter_us.max();
    s.compute_us_p50 = compute_us.percentile(50);
    s.compute_us_p99 = compute_us.percentile(99);
    s.compute_us_max = compute_us.max();
    s.deadline_misses = loop->counters().deadline_misses;
    s.ticks = loop->counters().ticks;
    s.airborne_ticks = airborne_ticks;
    s.poses = poses;
    s.poses_refused = loop->counters().poses_refused;
    s.commands_sent = commands_sent;
    const ardrone::SessionCounters& n = session_status.counters;
    s.at_datagrams = n.at_datagrams_sent;
    s.at_commands = n.at_commands_sent;
    s.send_errors = n.send_errors;
    s.navdata_accepted = n.navdata.accepted;
    s.navdata_rejected = n.navdata.rejected_total();
    s.navdata_foreign = n.navdata_foreign;
    s.navdata_stale = n.navdata_stale;
    s.navdata_missing = n.navdata_missing;
    s.drone_reconnects = n.reconnects;
    s.at_sends_deferred = n.at_sends_deferred;
    const mocap::ClientCounters& m = mocap->counters();
    s.mocap_datagrams = m.datagrams;
    s.mocap_rejected = m.rejected.total();
    s.mocap_rejected_source = m.rejected_source;
    s.mocap_udp_foreign = m.udp_foreign;
    s.mocap_rejected_pose = m.rejected_pose;
    s.mocap_udp_lost = m.udp_lost;
    s.mocap_udp_out_of_order = m.udp_out_of_order;
    s.mocap_udp_jumps = m.udp_jumps;
    s.mocap_late_reports = m.late_reports;
    s.mocap_reconnects = m.reconnects;
    if (recorder) {
      s.pcap_records = recorder->records();
      s.pcap_dropped = recorder->dropped();
    }
    set_text(s.flight_log, flight_log.current_path());
    s.flight_log_rows = flight_log.rows();
    s.flight_log_dropped = flight_log.dropped();
    status.store(s);
  }

  // Service thread: queue an operator request for the flight thread; returns its id.
  std::uint64_t push_request(SupervisorRequest request, int mission) {
    requests.store(RequestSlot{++request_counter, request, mission});
    return request_counter;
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
    d.session->start();
    d.mocap->start();
  } catch (const std::system_error& error) {
    spdlog::error("cannot open the drone or mocap sockets: {}", error.what());
    return kExitUnavailable;
  }
  try {
    d.control->start();
  } catch (const std::exception& error) {
    spdlog::error("cannot serve the control socket {}: {}", d.settings.control.path, error.what());
    return kExitUnavailable;
  }
  d.publish_status();
  if (!d.deadline_armed) d.arm_deadline(Clock::now());  // the session sent nothing yet
  d.start_service();
  auto guard = asio::make_work_guard(d.flight_io);
  auto service_guard = asio::make_work_guard(d.service_io);
  std::thread service([&d] { d.service_io.run(); });
  std::thread flight([&d] {
    const std::string granted = apply_realtime(d.settings.realtime);
    set_text(d.realtime, granted);
    spdlog::info("flight thread real-time: {}", granted);
    d.flight_io.run();
  });
  spdlog::info("quadtrackd {} running: config {}, drone {}:{}, mocap {}, missions {}, socket {}{}",
               d.options.version, d.options.config_path, d.settings.session.host,
               d.settings.session.at_port, d.settings.mocap.subscriptions.front().tracker,
               d.loop->mission_count(), d.settings.control.path,
               d.settings.autostart ? ", autostart" : "");
  // Config valid, sockets bound, threads running.
  d.notifier.ready();

  int code = kExitOk;
  TimePoint shutdown_deadline{};
  while (!d.exit_now.load()) {
    const auto sig = wait_process_signal(std::chrono::milliseconds(100));
    if (sig && sig->action == SignalAction::kIgnore) {
      spdlog::warn("{}: ignored ({})", sig->name,
                   d.airborne.load() ? "flying on" : "on the ground");
    } else if (sig && !d.shutdown.load()) {
      d.shutdown.store(true);
      d.notifier.stopping();
      shutdown_deadline = Clock::now() + from_seconds(d.settings.shutdown_timeout_s);
      spdlog::info("{}: {}", sig->name, d.airborne.load() ? "landing before exit" : "exiting");
    } else if (sig) {
      spdlog::info("{}: already stopping", sig->name);
    }
    if (d.shutdown.load() && Clock::now() > shutdown_deadline) {
      spdlog::error("still airborne {:.0f} s after the stop signal: exiting anyway",
                    d.settings.shutdown_timeout_s);
      code = kExitShutdownTimeout;
      break;
    }
  }
  if (!d.shutdown.load()) d.notifier.stopping();  // exit_when_landed, or the shutdown timeout
  asio::post(d.flight_io, [&d] {
    d.deadline.cancel();
    d.deadline_armed = false;  // no more ticks from what stopping sends
    d.mocap->stop();
    d.session->stop();
    d.flight_io.stop();
  });
  flight.join();
  // The final figures (the flight thread has stopped): the session's counters
  // include its last REF + hover PCMD, and the pcap holds every datagram.
  d.session_status = d.session->status();
  if (d.recorder && !d.recorder->drain(std::chrono::seconds(5)))
    spdlog::warn("--record {}: the writer did not catch up within 5 s", d.recorder->path());
  d.publish_status();
  asio::post(d.service_io, [&d] {
    d.service_timer.cancel();
    d.telemetry->stop();
    d.control->stop();
    d.service_io.stop();
  });
  service.join();
  d.flight_log.end_flight();
  const DaemonStatus s = d.status.load();
  spdlog::info(
      "quadtrackd exits ({}): {} ticks, {} poses, {} deadline misses; latency p50/p99/max "
      "{:.0f}/{:.0f}/{:.0f} us, jitter p50/p99/max {:.0f}/{:.0f}/{:.0f} us, compute "
      "p50/p99/max {:.0f}/{:.0f}/{:.0f} us",
      s.state, s.ticks, s.poses, s.deadline_misses, s.latency_us_p50, s.latency_us_p99,
      s.latency_us_max, s.jitter_us_p50, s.jitter_us_p99, s.jitter_us_max, s.compute_us_p50,
      s.compute_us_p99, s.compute_us_max);
  spdlog::info("datagrams: at_datagrams={} send_errors={} mocap_datagrams={}{}", s.at_datagrams,
               s.send_errors, s.mocap_datagrams,
               d.recorder ? fmt::format(" pcap_records={} pcap_dropped={} pcap={}", s.pcap_records,
                                        s.pcap_dropped, d.recorder->path())
                          : std::string());
  log_link_counters(d.session->status(), d.mocap->counters(), d.loop->counters());
  const ControlSocketCounters c = d.control->counters();
  spdlog::info(
      "control socket: accepted={} requests={} bad_requests={} oversized={} refused={} "
      "evicted={} idle_closed={} urgent_requests={} urgent_refused={}",
      c.accepted, c.requests, c.bad_requests, c.oversized, c.refused, c.evicted, c.idle_closed,
      c.urgent_requests, c.urgent_refused);
  return code;
}

}  // namespace quadtrack::daemon
