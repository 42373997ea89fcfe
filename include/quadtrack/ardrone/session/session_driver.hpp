// How a SessionCore is driven between ticks, in one place for ardrone::Session
// (its sockets and timer) and for the daemon's pure flight core (a replay, a
// virtual flight): the order in which latched flight requests are handed
// over, the test of an immediate send after a control tick, and when the
// next keep-alive tick is due. SessionDriver is the single-threaded whole
// (latest command, latched requests, SessionCore); Session keeps its own
// cross-thread slots and calls the free functions.
#pragma once

#include <array>
#include <cstdint>

#include "quadtrack/ardrone/session/session_core.hpp"

namespace quadtrack::ardrone {

// Latched requests (a bit per FlightRequest) are handed to the core in this
// order: emergency first, so that it is never lost or overtaken by a lesser
// request of the same tick; land after take-off, so that it wins.
inline constexpr std::array<FlightRequest, 4> kRequestOrder = {
    FlightRequest::kEmergency, FlightRequest::kClearEmergency, FlightRequest::kTakeoff,
    FlightRequest::kLand};
inline constexpr std::size_t kRequestKinds = 5;  // FlightRequest values

// Hands the `pending` requests to `core` in kRequestOrder; `id_of(kind)` is
// the id of the latest request of that kind.
template <class IdOf>
void take_requests(SessionCore& core, std::uint32_t pending, IdOf&& id_of, TimePoint now) {
  if (pending == 0) return;
  for (const FlightRequest r : kRequestOrder) {
    const auto kind = static_cast<std::size_t>(r);
    if ((pending & (1u << kind)) != 0) core.request(r, now, id_of(kind));
  }
}

// After a control tick at `now`: may its command leave at once (flying under
// command, below the send-rate ceiling)? A command the ceiling holds back is
// counted (at_sends_deferred): the keep-alive sends it.
bool claim_send_now(SessionCore& core, TimePoint now);

// Why a session tick ran: its keep-alive timer, or at once (its start, or a
// control tick's immediate send).
enum class SessionTickCause : std::uint8_t { kKeepalive, kAtOnce };

// When the next keep-alive tick is due after a tick at `now` that was due at
// `due`: a period after the due time, never in the past (a stalled thread
// does not burst to catch up); a period after `now` for a tick run at once.
TimePoint next_keepalive(SessionTickCause cause, TimePoint due, TimePoint now, Duration period);

class SessionDriver {
 public:
  explicit SessionDriver(const SessionSettings& settings) : core_(settings) {}

  SessionCore& core() { return core_; }
  const SessionStatus& status() const { return core_.status(); }
  const SessionSettings& settings() const { return core_.settings(); }

  // The latest command, handed over at `t` (its age counts from there).
  void set_command(const SessionCommand& command, TimePoint t) {
    command_ = command;
    command_time_ = t;
  }
  // Latched for the next tick; returns its id (0 for kNone, which latches nothing).
  std::uint32_t request(FlightRequest request);
  // The same with the caller's id (Session numbers its requests as they come).
  void latch(FlightRequest request, std::uint32_t id);

  // SessionCore::start and its first tick, at once.
  void start(TimePoint t, SessionOutput& out);
  // One tick at `t`: the latched requests, then SessionCore::update.
  void tick(TimePoint t, SessionTickCause cause, SessionOutput& out);
  // When the keep-alive tick is due (after start()).
  TimePoint keepalive_due() const { return keepalive_due_; }

 private:
  SessionCore core_;
  SessionCommand command_;
  TimePoint command_time_{};
  std::uint32_t pending_ = 0;  // a bit per FlightRequest
  std::array<std::uint32_t, kRequestKinds> ids_{};
  std::uint32_t counter_ = 0;
  TimePoint keepalive_due_{};
};

}  // namespace quadtrack::ardrone
