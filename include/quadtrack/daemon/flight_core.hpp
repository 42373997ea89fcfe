// The daemon's flight thread without I/O or a clock: the one tick schedule
// that quadtrackd, quadtrack-replay and the virtual flight all drive. Events
// come in with their times (a pose, an extra tracker's pose, a navdata
// datagram, the deadline, the session's keep-alive); the answers go out: the
// datagrams to send now (ardrone::SessionOutput), whether a tick's command
// leaves at once, when the next deadline and keep-alive are due, and the
// tick itself (FlightLoopOutput: the supervisor's verdict, the flight-log
// columns, the status figures). Callers carry the answers out and decide
// nothing about a tick:
//
//   core.start(t, out);  send(out);  core.begin_deadlines(first_send_time);
//   on a datagram at t:  while (core.deadline_before(t)) tick(kDeadline);
//   on a pose:           core.tick(in);  if (core.hand_over(t)) { core.send_now(t, out); send(out); }
//   on the keep-alive:   core.keepalive(t, out);  send(out);
//
// Nothing allocates after construction.
#pragma once

#include <cstddef>
#include <memory>
#include <span>

#include "quadtrack/ardrone/session/session_driver.hpp"
#include "quadtrack/daemon/flight_loop.hpp"

namespace quadtrack::daemon {

// One flight-loop tick.
struct FlightTickInput {
  TickCause cause = TickCause::kPose;
  // kPose: the pose (its receive time is the tick's time); kDeadline: null
  // (the tick's time is the deadline's).
  const mocap::TrackedPose* pose = nullptr;
  // When the tick really began, for the timing figures only; TimePoint{}: its time.
  TimePoint started{};
  SupervisorRequest request = SupervisorRequest::kNone;
  int mission = -1;
  bool shutdown = false;
};

class FlightCore {
 public:
  // `idle_period`: the slow deadline on the ground without mocap
  // (kIdleDeadline; quadtrackd shortens it under a short systemd watchdog).
  FlightCore(std::unique_ptr<FlightLoop> loop, const ardrone::SessionSettings& session,
             Duration idle_period = kIdleDeadline);

  // The session starts connecting at `t`: its first tick, at once.
  void start(TimePoint t, ardrone::SessionOutput& out);
  // The first deadline counts from `t` (the session's first datagram, a time a
  // capture shows); later calls change nothing.
  void begin_deadlines(TimePoint t);
  // One datagram from the drone's navdata port, read at `t`.
  void on_navdata(std::span<const std::uint8_t> bytes, TimePoint t);
  // A pose of extra tracker `index` (1 .. kMaxExtraTrackers): for the next tick.
  void on_extra_pose(std::size_t index, const mocap::TrackedPose& pose);

  // An armed deadline is due before `t`: it ticks before what came at `t`
  // is handled (at `t` itself the datagram goes first, as asio runs a ready
  // socket before an expired timer).
  bool deadline_before(TimePoint t) const { return deadline_armed_ && deadline_ < t; }
  bool deadline_armed() const { return deadline_armed_; }
  TimePoint deadline() const { return deadline_; }

  // One flight-loop tick: supervisor and controller, the flight request to
  // the session, the next deadline armed. Then hand_over().
  const FlightLoopOutput& tick(const FlightTickInput& in);
  // The tick's command reaches the session at `t`: true if it leaves at once
  // (then send_now(t)); otherwise the keep-alive carries it.
  bool hand_over(TimePoint t);
  // The immediate send of a handed-over command: a session tick at `t`.
  void send_now(TimePoint t, ardrone::SessionOutput& out);
  // The session's keep-alive tick at `t` (due at keepalive_due()).
  void keepalive(TimePoint t, ardrone::SessionOutput& out);
  TimePoint keepalive_due() const { return driver_.keepalive_due(); }
  // The last datagram before stopping (SessionCore::stop).
  void stop(TimePoint t, ardrone::SessionOutput& out);

  // The last tick.
  const FlightLoopInput& input() const { return in_; }
  const FlightLoopOutput& output() const { return out_; }
  // The next deadline is the slow idle one (idle_deadline()).
  bool idle_wait() const { return idle_wait_; }
  const FlightLoop& loop() const { return *loop_; }
  const ardrone::SessionStatus& session() const { return driver_.status(); }
  ardrone::SessionCore& session_core() { return driver_.core(); }

 private:
  std::unique_ptr<FlightLoop> loop_;
  ardrone::SessionDriver driver_;
  Duration deadline_period_;
  Duration idle_period_;
  bool deadline_armed_ = false;
  TimePoint deadline_{};
  bool idle_wait_ = false;
  FlightLoopInput in_;
  FlightLoopOutput out_;
};

}  // namespace quadtrack::daemon
