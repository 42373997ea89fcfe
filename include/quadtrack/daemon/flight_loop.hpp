// One control-loop tick, without I/O: the latest pose and session status in,
// the command, the flight request and one flight-log row out.
//
//   tick = adapters (pose, navdata) -> controller -> supervisor -> command
//
// The daemon's flight thread runs it on every mocap pose (and on a deadline
// timer when poses stop, so the failsafes still run) and sends what it
// returns; the replay tool runs the same class over a capture on a virtual
// clock. It reads no clock: the tick's time comes in. Nothing allocates after
// construction.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "quadtrack/ardrone/session/session_core.hpp"
#include "quadtrack/ardrone/session/session_status.hpp"
#include "quadtrack/control/controller.hpp"
#include "quadtrack/control/follow/follow_reference.hpp"
#include "quadtrack/daemon/frame_check.hpp"
#include "quadtrack/daemon/supervisor.hpp"
#include "quadtrack/mocap/client/vrpn_client.hpp"

namespace quadtrack::daemon {

struct FlightLoopSettings {
  double nominal_period_s = 0.01;  // the mocap report period (1 / control.rate_hz)
  // No pose for deadline_factor periods: tick anyway (the daemon's timer).
  double deadline_factor = 1.5;
  // A tick later than (deadline_factor + 0.5) periods after the previous one
  // missed its deadline: the deadline tick itself came half a period late.
  double miss_factor = 2.0;
  bool autostart = false;

  // No pose for this long after a tick: the deadline tick (deadline_factor periods).
  Duration deadline_period() const { return from_seconds(deadline_factor * nominal_period_s); }
};

// On the ground with no mocap pose for kIdleAfterNoPoseS, the daemon's
// deadline ticks slow down to kIdleDeadline: nothing can take off without
// fresh mocap (the supervisor requires it), so the failsafes have nothing to
// guard, and a daemon left running without a simulator or mocap system should
// not spin at 66 Hz. The first pose ticks at once again (poses do not wait for
// the deadline). Here, not in the daemon, so that a replay arms the same.
inline constexpr double kIdleAfterNoPoseS = 1.0;
inline constexpr Duration kIdleDeadline = std::chrono::milliseconds(100);

// The extra trackers (mocap.extra_trackers) a flight loop takes poses of:
// subscriptions 1 .. kMaxExtraTrackers of the VRPN client.
inline constexpr std::size_t kMaxExtraTrackers = 8;

// One named mission: its own controller (all built at start-up, so switching
// missions in flight allocates nothing).
struct FlightMission {
  std::string name;
  std::unique_ptr<control::Controller> controller;
  // A follow mission: the VRPN subscription of its target (1 .. kMaxExtraTrackers);
  // 0: none.
  std::size_t target = 0;
};

enum class TickCause : std::uint8_t { kPose, kDeadline };

struct FlightLoopInput {
  TimePoint now{};  // this tick (the daemon: a pose's receive time, or the deadline)
  // When the tick really began, for the timing figures only (interval, jitter,
  // deadline misses); TimePoint{}: `now` (a replay, a test).
  TimePoint started{};
  TickCause cause = TickCause::kPose;
  bool has_pose = false;  // a new pose for this tick
  mocap::TrackedPose pose;
  const ardrone::SessionStatus* session = nullptr;  // the latest snapshot (required)
  SupervisorRequest request = SupervisorRequest::kNone;
  int mission = -1;  // kMission: index into the missions (-1: the current one)
  bool shutdown = false;
  // The previous tick armed the daemon's slow idle deadline (on the ground,
  // no mocap): the interval since then is not a deadline miss.
  bool after_idle_wait = false;
  // New poses of the extra trackers since the last tick (a follow mission's
  // target): extra[i] is subscription i + 1.
  std::array<bool, kMaxExtraTrackers> has_extra{};
  std::array<mocap::TrackedPose, kMaxExtraTrackers> extra{};
};

struct FlightLoopOutput {
  // The tick's time: `in.now`, or the previous tick's if that was later (ticks
  // are never earlier than the one before; see FlightLoopCounters::late_ticks).
  TimePoint now{};
  ardrone::SessionCommand command;                                        // for Session::send_now
  ardrone::FlightRequest flight_request = ardrone::FlightRequest::kNone;  // for Session::request
  SupervisorResult result = SupervisorResult::kSteady;
  SupervisorOutput supervisor;
  control::ControllerOutput control;  // the flight-log row's controller columns
  const char* mission = "";           // the active mission's name
  // Unknown is NaN: no pose yet; no navdata on this connection (after a
  // loss too); no demo block. Never a placeholder that reads as a value.
  double pose_age_s = 0;
  double navdata_age_s = 0;
  double battery_pct = 0;
  double interval_s = 0;  // since the previous tick (0 on the first)
  double jitter_s = 0;    // |interval - nominal period| (0 on the first)
  bool deadline_miss = false;
  bool airborne = false;  // taking off .. landing: the flight log records this tick
  // The active mission follows a target (mission.type follow): its state,
  // the target's age and speed, and the events of this tick (to log).
  bool follow = false;
  control::FollowStatus follow_status;
  // The mocap-frame checks: their verdicts this tick, and a line to log when
  // one of them found something (frame_event) or refused a take-off (the
  // supervisor's refused_because kFrameGround: frame_message says why).
  FrameCheckOutput frame;
  const char* frame_message = "";
  bool frame_event = false;
};

struct FlightLoopCounters {
  std::uint64_t ticks = 0;
  std::uint64_t pose_ticks = 0;
  std::uint64_t deadline_ticks = 0;
  std::uint64_t deadline_misses = 0;
  std::uint64_t transitions = 0;
  std::uint64_t refused_requests = 0;
  // Poses the active controller's estimator refused as out of reach (its jump
  // gate), and its re-locations (estimation/jump_gate.hpp).
  std::uint64_t poses_refused = 0;
  std::uint64_t pose_relocations = 0;
  // Ticks handed over with a time before the previous tick's, run at the
  // previous tick's time. The daemon can do that after a stall: a datagram on
  // one socket runs the expired deadline tick (InputOrder) before a pose that
  // arrived earlier on the other socket has been read.
  std::uint64_t late_ticks = 0;
};

// After the tick `out`, with the session as it was at its start: is the
// next deadline the slow idle one (on the ground, supervisor and drone, no
// pose for kIdleAfterNoPoseS)?
bool idle_deadline(const FlightLoopOutput& out, const ardrone::SessionStatus& session);

// "tracking -> holding: target_stale" (or "tracking: fence_reached" without a
// state change) into `buffer`, NUL-terminated; returns the length. Allocates nothing.
std::size_t describe(const control::FollowEvent& event, char* buffer, std::size_t size) noexcept;

class FlightLoop {
 public:
  // `missions` must not be empty; index 0 is the default (`mission`). Time 0
  // of the controllers is `origin` until the first pose, then that pose's
  // receive time: at the first pose every controller starts afresh (before
  // it they can only idle), so what they compute depends on nothing earlier
  // and a replay of a capture that holds that pose computes the same.
  FlightLoop(const FlightLoopSettings& settings, const SupervisorSettings& supervisor,
             std::vector<FlightMission> missions, TimePoint origin);

  void update(const FlightLoopInput& in, FlightLoopOutput& out);

  // The index of a mission by name, -1 if none.
  int find_mission(const char* name) const;
  std::size_t mission_count() const { return missions_.size(); }
  const std::string& mission_name(std::size_t i) const { return missions_[i].name; }
  const FlightLoopCounters& counters() const { return counters_; }
  const Supervisor& supervisor() const { return supervisor_; }
  const FrameCheck& frame_check() const { return frame_check_; }
  const FlightLoopSettings& settings() const { return settings_; }
  TimePoint origin() const { return origin_; }

 private:
  // What the parts of one tick pass on.
  struct Tick {
    TimePoint now{};
    double t = 0;  // on the controllers' clock
    bool new_navdata = false;
    bool battery_known = false;
    bool pose_taken = false;  // a new pose the estimator took
  };
  TimePoint clock_tick(const FlightLoopInput& in, FlightLoopOutput& out);
  void read_navdata(const ardrone::SessionStatus& s, Tick& tick, FlightLoopOutput& out);
  control::ControllerInput run_controllers(const FlightLoopInput& in,
                                           const ardrone::SessionStatus& s, Tick& tick,
                                           FlightLoopOutput& out);
  void check_frame(const ardrone::SessionStatus& s, const Tick& tick, FlightLoopOutput& out);
  void supervise(const FlightLoopInput& in, const ardrone::SessionStatus& s, const Tick& tick,
                 FlightLoopOutput& out);
  SupervisorInput supervisor_input(const FlightLoopInput& in, const ardrone::SessionStatus& s,
                                   const Tick& tick, std::size_t candidate,
                                   const FlightLoopOutput& out) const;
  void make_command(const control::ControllerInput& ci, FlightLoopOutput& out);

  FlightLoopSettings settings_;
  Supervisor supervisor_;
  std::vector<FlightMission> missions_;
  std::vector<const control::FollowReference*> follows_;  // per mission, nullptr if not follow
  std::size_t active_ = 0;
  TimePoint origin_;
  FlightLoopCounters counters_;
  TimePoint last_now_{};  // the previous tick's time (FlightLoopOutput::now)
  bool has_last_tick_ = false;
  TimePoint last_tick_{};
  bool has_pose_ = false;
  mocap::TrackedPose last_pose_;
  TimePoint last_navdata_time_{};
  ControlDemand demand_ = ControlDemand::kIdle;  // the supervisor's, from the previous tick
  FrameCheck frame_check_;
  SupervisorState state_ = SupervisorState::kInit;  // the supervisor's, from the previous tick
  bool takeoff_began_ = false;                      // the previous tick asked for a take-off
  bool controller_flew_ = false;                    // the previous tick ran the controller flying
  control::Target hold_target_ = control::Target::Zero();
};

}  // namespace quadtrack::daemon
