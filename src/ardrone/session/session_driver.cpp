#include "quadtrack/ardrone/session/session_driver.hpp"

#include <algorithm>

namespace quadtrack::ardrone {

bool claim_send_now(SessionCore& core, TimePoint now) {
  if (core.may_send_now(now)) return true;
  if (core.flying_under_command() && !core.status().degraded) core.on_send_deferred();
  return false;
}

TimePoint next_keepalive(SessionTickCause cause, TimePoint due, TimePoint now, Duration period) {
  if (cause == SessionTickCause::kAtOnce) return now + period;
  return std::max(due + period, now);
}

std::uint32_t SessionDriver::request(FlightRequest request) {
  if (request == FlightRequest::kNone) return 0;
  latch(request, ++counter_);
  return counter_;
}

void SessionDriver::latch(FlightRequest request, std::uint32_t id) {
  const auto kind = static_cast<std::size_t>(request);
  if (request == FlightRequest::kNone || kind >= kRequestKinds) return;
  ids_[kind] = id;
  pending_ |= 1u << kind;
}

void SessionDriver::start(TimePoint t, SessionOutput& out) {
  core_.start(t);
  tick(t, SessionTickCause::kAtOnce, out);
}

void SessionDriver::tick(TimePoint t, SessionTickCause cause, SessionOutput& out) {
  take_requests(core_, pending_, [this](std::size_t kind) { return ids_[kind]; }, t);
  pending_ = 0;
  core_.update(t, command_, command_time_, out);
  keepalive_due_ = next_keepalive(cause, keepalive_due_, t, core_.settings().period());
}

}  // namespace quadtrack::ardrone
