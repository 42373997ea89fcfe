#include "request_relay.hpp"

#include <cstdio>
#include <cstring>
#include <string_view>
#include <thread>

#include "quadtrack/daemon/reason_text.hpp"

namespace quadtrack::daemon {

RequestVerdict verdict_of(std::uint64_t id, const FlightLoopOutput& out,
                          const ardrone::SessionStatus& session) {
  const SupervisorOutput& so = out.supervisor;
  RequestVerdict v;
  v.id = id;
  TransitionReason why = TransitionReason::kNone;
  if (so.request_refused) {
    v.verdict = Verdict::kRefused;
    why = so.refused_because;
  } else if (so.request_pending || so.request_in_effect) {
    v.verdict = so.request_pending ? Verdict::kPending : Verdict::kInEffect;
    why = so.request_note;
  }
  if (v.verdict != Verdict::kAccepted) describe_reason(why, session, v.reason, sizeof v.reason);
  // A refused take-off on the frame check says what it found and how to fix it.
  if (so.request_refused && why == TransitionReason::kFrameGround && out.frame_message[0] != '\0')
    std::snprintf(v.reason, sizeof v.reason, "%s: %s", to_string(why), out.frame_message);
  return v;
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

std::string RequestRelay::ask(SupervisorRequest request, int mission) {
  const std::uint64_t id = ++counter_;
  requests_.store(Slot{id, request, mission});
  const TimePoint until = Clock::now() + kVerdictWait;
  RequestVerdict v;
  while (Clock::now() < until) {
    if (verdicts_.load(v) && v.id == id)
      return reply_verdict(v.verdict,
                           std::string_view(v.reason, ::strnlen(v.reason, sizeof v.reason)));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return reply_error("no verdict from the flight loop within 1 s (is it stalled?)");
}

bool RequestRelay::take(SupervisorRequest& request, int& mission, std::uint64_t& id) {
  Slot s;
  if (!requests_.load(s) || s.id == seen_) return false;
  seen_ = s.id;
  request = s.request;
  mission = s.mission;
  id = s.id;
  return true;
}

}  // namespace quadtrack::daemon
