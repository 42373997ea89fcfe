#include "flight_thread.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <asio/post.hpp>
#include <cmath>

#include "quadtrack/daemon/app/flight_log_row.hpp"

namespace quadtrack::daemon {

namespace {

double to_us(Duration d) { return std::chrono::duration<double, std::micro>(d).count(); }

// The flight thread publishes its status this often (and at each transition);
// faster when telemetry asks for more.
constexpr Duration kStatusPeriod = std::chrono::milliseconds(100);

}  // namespace

void FlightThread::InputOrder::on_datagram(const TapRecord& record) noexcept {
  // The first deadline counts from the session's first datagram (its
  // start), a time the capture shows.
  if (!outgoing_too_ && !t_.core_.deadline_armed()) {
    t_.core_.begin_deadlines(record.time);
    t_.arm_deadline_timer();
  }
  if (outgoing_too_ || record.direction == TapDirection::kIn) {
    while (!t_.stopped_ && t_.core_.deadline_before(record.time)) t_.tick(TickCause::kDeadline, nullptr);
  }
  if (t_.recorder_) t_.recorder_->on_datagram(record);
}

FlightThread::FlightThread(const DaemonSettings& settings, const std::string& record_path,
                           Duration idle_period, RequestRelay& relay, FlightShared& shared)
    : settings_(settings),
      relay_(relay),
      shared_(shared),
      recorder_(record_path.empty() ? nullptr : std::make_unique<PcapRecorder>(record_path)),
      core_(make_flight_loop(settings, start_time_), settings.session, idle_period),
      sockets_(io_, settings.session),
      status_period_(kStatusPeriod),
      flight_log_(settings.flight_log) {
  mocap_.emplace(io_, settings.mocap);
  sockets_.set_tap(&session_order_);
  mocap_->set_tap(&mocap_order_);
  mocap_->on_pose([this](std::size_t index, const mocap::TrackedPose& pose) {
    if (index == 0) {
      tick(TickCause::kPose, &pose);
    } else {
      core_.on_extra_pose(index, pose);  // a follow target: for the next tick
    }
  });
  if (settings.telemetry.enabled)
    status_period_ = std::clamp<Duration>(from_seconds(1.0 / settings.telemetry.rate_hz),
                                          std::chrono::milliseconds(10), kStatusPeriod);
}

void FlightThread::start() {
  sockets_.open([this](std::span<const std::uint8_t> bytes, TimePoint now) {
    core_.on_navdata(bytes, now);
    change_log_.update(core_.session());
  });
  const TimePoint now = Clock::now();
  core_.start(now, session_out_);
  spdlog::info("ardrone: connecting to {}:{} (AT) / {} (navdata) from local ports {} / {}",
               settings_.session.host, settings_.session.at_port, settings_.session.navdata_port,
               sockets_.local_at_port(), sockets_.local_navdata_port());
  send_session();
  arm_keepalive_timer();
  mocap_->start();
  // The session sent nothing yet (a refused send): the deadline counts from now.
  core_.begin_deadlines(Clock::now());
  arm_deadline_timer();
}

void FlightThread::run(const std::string& realtime) {
  set_text(realtime_, realtime);
  io_.run();
}

void FlightThread::stop() {
  asio::post(io_, [this] {
    deadline_timer_.cancel();
    keepalive_timer_.cancel();
    stopped_ = true;  // no more ticks from what stopping sends
    mocap_->stop();
    // A last REF + hover PCMD, so the drone holds position, not its last motion.
    core_.stop(Clock::now(), session_out_);
    sockets_.send(session_out_, core_.session_core());
    sockets_.close();
    io_.stop();
  });
}

void FlightThread::finish() {
  if (recorder_ && !recorder_->drain(std::chrono::seconds(5)))
    spdlog::warn("--record {}: the writer did not catch up within 5 s", recorder_->path());
  publish_status();
  flight_log_.end_flight();
}

// The session's datagrams of this tick, sent; when the last AT datagram left.
TimePoint FlightThread::send_session() {
  const TimePoint sent = sockets_.send(session_out_, core_.session_core());
  change_log_.update(core_.session());
  return sent;
}

void FlightThread::arm_deadline_timer() {
  if (stopped_ || !core_.deadline_armed()) return;
  const TimePoint at = core_.deadline();
  deadline_timer_.expires_at(at);
  deadline_timer_.async_wait([this, at](const asio::error_code& error) {
    // A timer re-armed after it had expired still runs its old handler: skip that.
    if (!error && !stopped_ && at == core_.deadline()) tick(TickCause::kDeadline, nullptr);
  });
}

void FlightThread::arm_keepalive_timer() {
  if (stopped_) return;
  const TimePoint due = core_.keepalive_due();
  keepalive_timer_.expires_at(due);
  // An immediate send re-arms the timer; one that had already expired still
  // runs its old handler, which must not tick again (an extra datagram, and
  // one a replay of the capture could not place).
  keepalive_timer_.async_wait([this, due](const asio::error_code& error) {
    if (!error && !stopped_ && due == core_.keepalive_due()) keepalive();
  });
}

void FlightThread::keepalive() {
  core_.keepalive(Clock::now(), session_out_);
  send_session();
  arm_keepalive_timer();
}

void FlightThread::tick(TickCause cause, const mocap::TrackedPose* pose) {
  const TimePoint start = Clock::now();
  FlightTickInput in;
  in.cause = cause;
  in.pose = pose;
  in.started = start;
  if (pose != nullptr) ++poses_;
  relay_.take(in.request, in.mission, request_id_);
  request_ = in.request;
  in.shutdown = shared_.shutdown.load(std::memory_order_relaxed);
  core_.tick(in);
  // The one place a command leaves: at once, if the drone flies under command.
  // Whether it may (the send-rate ceiling) is judged at the tick's time, which
  // the capture holds, not at this handler's clock, which it does not: so a
  // replay decides the same under any load. The tick's time is at or before
  // now, so this can only hold a send back that the clock would have let go.
  const TimePoint now = Clock::now();
  TimePoint sent{};
  if (core_.hand_over(core_.output().now)) {
    core_.send_now(now, session_out_);
    sent = send_session();
    arm_keepalive_timer();
  }
  after_tick(start, sent, pose);
  arm_deadline_timer();
}

// What the tick did: reported, counted, recorded, published.
void FlightThread::after_tick(TimePoint start, TimePoint sent, const mocap::TrackedPose* pose) {
  const FlightLoopInput& in = core_.input();
  const FlightLoopOutput& out = core_.output();
  reports_.on_tick(in, out, core_.loop(), core_.session(), flight_log_.current_path());
  if (sent != TimePoint{}) ++commands_sent_;  // a datagram left (none while not flying it)
  const double compute = to_us(Clock::now() - start);
  // A latency only where a command left.
  const bool timed = pose != nullptr && sent != TimePoint{};
  const double latency = timed ? to_us(sent - pose->receive_time) : std::nan("");
  compute_us_.add(compute);
  if (timed) latency_us_.add(latency);
  if (out.interval_s > 0 && !in.after_idle_wait) jitter_us_.add(out.jitter_s * 1e6);
  if (out.result == SupervisorResult::kTransition) record_flight_edges(out);
  if (out.airborne) {
    ++airborne_ticks_;
    flight_log_.push(flight_log_row(out, latency, compute));
  }
  if (request_ != SupervisorRequest::kNone) {
    const RequestVerdict v = verdict_of(request_id_, out, core_.session());
    relay_.answer(v);
    reports_.on_request(request_, v, out);
  }
  shared_.progress.store(core_.loop().counters().ticks, std::memory_order_relaxed);
  if (start - last_publish_ >= status_period_ || out.result == SupervisorResult::kTransition) {
    publish_status();
    last_publish_ = start;
  }
  shared_.airborne.store(out.airborne, std::memory_order_relaxed);
  if ((in.shutdown && out.supervisor.may_exit) ||
      (settings_.exit_when_landed && out.supervisor.flight_ended))
    shared_.exit_now.store(true);
}

// Flight log: a file per flight, from take-off to landed (flushed on failsafe).
void FlightThread::record_flight_edges(const FlightLoopOutput& out) {
  const bool was_airborne = shared_.airborne.load(std::memory_order_relaxed);
  if (out.airborne && !was_airborne) flight_log_.begin_flight(out.now, out.mission);
  if (!out.airborne && was_airborne) flight_log_.end_flight();
  if (out.supervisor.state == SupervisorState::kFailsafe) flight_log_.flush();
}

}  // namespace quadtrack::daemon
