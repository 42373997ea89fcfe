// quadtrackd's log lines about its ticks (spdlog's asynchronous logger, so
// the flight thread never waits on a write): the supervisor's transitions
// with a mission summary, the frame checks, the estimator's jump gate, a
// follow mission's events, a model mismatch, why autostart waits, and the
// verdicts on operator requests. Each says what it found once, then at most
// so often. Flight thread only.
#pragma once

#include <cstdint>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/daemon/flight_loop.hpp"
#include "request_relay.hpp"

namespace quadtrack::daemon {

class FlightReports {
 public:
  // Everything the tick `in` -> `out` has to say; `flight_log` names the
  // current flight log (for the mismatch line).
  void on_tick(const FlightLoopInput& in, const FlightLoopOutput& out, const FlightLoop& loop,
               const ardrone::SessionStatus& session, const char* flight_log);
  // The verdict on the tick's operator request.
  void on_request(SupervisorRequest request, const RequestVerdict& verdict,
                  const FlightLoopOutput& out);

  // "flying -> failsafe: mocap_stale", the last transition (for the status).
  const char* last_transition() const { return transition_; }
  const char* last_follow_event() const { return follow_event_; }

 private:
  void transition(const FlightLoopOutput& out);
  void pose_gate(const FlightLoopInput& in, const FlightLoopOutput& out, const FlightLoop& loop);
  void mismatch(const FlightLoopOutput& out, const char* flight_log);
  void autostart_wait(const FlightLoopInput& in, const FlightLoopOutput& out,
                      const FlightLoop& loop, const ardrone::SessionStatus& session);
  void follow(const FlightLoopOutput& out);

  char transition_[96] = {};
  char follow_event_[64] = {};
  double mission_sum_d2_ = 0, mission_max_d_ = 0;  // over the ticks flown on the mission
  std::uint64_t mission_ticks_ = 0;
  std::uint64_t poses_refused_logged_ = 0;  // the jump gate's count at its last line
  TimePoint last_refusal_log_{};
  TransitionReason autostart_wait_logged_ = TransitionReason::kNone;
  TimePoint last_autostart_wait_log_{};
};

// The distance to the target, unknown (NaN) before the first pose: the
// controller's figure is then from its initial estimate, not the drone.
double known_distance(const FlightLoopOutput& out);

}  // namespace quadtrack::daemon
