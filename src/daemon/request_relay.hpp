// quadtrackd's operator requests between its threads: the service thread
// queues one and waits for the supervisor's verdict on it (accepted, or
// pending / in effect / refused with the reason in the operator's words,
// reason_text.hpp); the flight thread takes it at its next tick and answers.
// Lock-free latest-value slots both ways; one request at a time (the service
// thread waits), so none overwrites another unheard.
#pragma once

#include <cstdint>
#include <string>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/common/latest_value.hpp"
#include "quadtrack/daemon/flight_loop.hpp"
#include "quadtrack/daemon/io/control_protocol.hpp"

namespace quadtrack::daemon {

// The supervisor's verdict on request `id`.
struct RequestVerdict {
  std::uint64_t id = 0;
  Verdict verdict = Verdict::kAccepted;
  char reason[400] = {};  // with a frame check's line, what it found
};

// What the supervisor said of the tick's request `id`, from its output.
RequestVerdict verdict_of(std::uint64_t id, const FlightLoopOutput& out,
                          const ardrone::SessionStatus& session);

SupervisorRequest supervisor_request(OperatorCommand command);

class RequestRelay {
 public:
  // How long the service thread waits: a tick is 10 ms (100 ms idle on the
  // ground), so only a stalled flight thread takes this long.
  static constexpr Duration kVerdictWait = std::chrono::seconds(1);

  // Service thread: queues the request and returns the reply line with the verdict.
  std::string ask(SupervisorRequest request, int mission);
  // Flight thread: the request not taken yet, if any (its id in `id`).
  bool take(SupervisorRequest& request, int& mission, std::uint64_t& id);
  // Flight thread: the verdict on the request taken at this tick.
  void answer(const RequestVerdict& verdict) { verdicts_.store(verdict); }

 private:
  struct Slot {
    std::uint64_t id = 0;
    SupervisorRequest request = SupervisorRequest::kNone;
    int mission = -1;
  };
  LatestValue<Slot> requests_;             // one writer: the service thread
  LatestValue<RequestVerdict> verdicts_;   // one writer: the flight thread
  std::uint64_t counter_ = 0;              // service thread
  std::uint64_t seen_ = 0;                 // flight thread
};

}  // namespace quadtrack::daemon
