// ardrone::Session without its sockets and timer, for the replay and the
// virtual daemon: the latest command (set_command), flight requests latched
// and taken at the next tick in Session's order (emergency first, land after
// take-off), and Session::send_now's test. The caller decides when it ticks.
#pragma once

#include <array>
#include <cstdint>

#include "quadtrack/ardrone/session/session_core.hpp"

namespace quadtrack::replay {

class SessionMirror {
 public:
  explicit SessionMirror(const ardrone::SessionSettings& settings) : core_(settings) {}

  ardrone::SessionCore& core() { return core_; }
  const ardrone::SessionStatus& status() const { return core_.status(); }

  void set_command(const ardrone::SessionCommand& command, TimePoint t) {
    command_ = command;
    command_time_ = t;
  }
  void request(ardrone::FlightRequest request) {
    if (request == ardrone::FlightRequest::kNone) return;
    const auto kind = static_cast<std::size_t>(request);
    ids_[kind] = ++counter_;
    pending_ |= 1u << kind;
  }
  // Session::send_now sends at once only while the drone flies under command,
  // below the send-rate ceiling.
  bool sends_now(TimePoint t) const { return core_.may_send_now(t); }

  // Session::tick at `t`: the requests, then SessionCore::update.
  void tick(TimePoint t, ardrone::SessionOutput& out) {
    if (pending_ != 0) {
      using ardrone::FlightRequest;
      for (const FlightRequest r : {FlightRequest::kEmergency, FlightRequest::kClearEmergency,
                                    FlightRequest::kTakeoff, FlightRequest::kLand}) {
        const auto kind = static_cast<std::size_t>(r);
        if ((pending_ & (1u << kind)) != 0) core_.request(r, t, ids_[kind]);
      }
      pending_ = 0;
    }
    core_.update(t, command_, command_time_, out);
  }

 private:
  ardrone::SessionCore core_;
  ardrone::SessionCommand command_;
  TimePoint command_time_{};
  std::uint32_t pending_ = 0;  // a bit per FlightRequest
  std::array<std::uint32_t, 5> ids_{};
  std::uint32_t counter_ = 0;
};

}  // namespace quadtrack::replay
