#include "quadtrack/ardrone/session/session_status.hpp"

#include <cstdio>

#include "quadtrack/ardrone/navdata_state.hpp"

namespace quadtrack::ardrone {

std::string_view to_string(LinkState state) {
  switch (state) {
    case LinkState::kIdle:
      return "idle";
    case LinkState::kConnecting:
      return "connecting";
    case LinkState::kConfiguring:
      return "configuring";
    case LinkState::kReady:
      return "ready";
  }
  return "unknown";
}

std::string_view to_string(FlightRequest request) {
  switch (request) {
    case FlightRequest::kNone:
      return "none";
    case FlightRequest::kTakeoff:
      return "takeoff";
    case FlightRequest::kLand:
      return "land";
    case FlightRequest::kEmergency:
      return "emergency";
    case FlightRequest::kClearEmergency:
      return "clear_emergency";
  }
  return "unknown";
}

std::string_view to_string(RequestState state) {
  switch (state) {
    case RequestState::kNone:
      return "none";
    case RequestState::kPending:
      return "pending";
    case RequestState::kInProgress:
      return "in_progress";
    case RequestState::kDone:
      return "done";
    case RequestState::kFailed:
      return "failed";
  }
  return "unknown";
}

std::string_view to_string(SessionError error) {
  switch (error) {
    case SessionError::kNone:
      return "none";
    case SessionError::kNoNavdata:
      return "no_navdata";
    case SessionError::kConfigNotAcknowledged:
      return "config_not_acknowledged";
    case SessionError::kNotReady:
      return "not_ready";
    case SessionError::kTakeoffRefused:
      return "takeoff_refused";
    case SessionError::kTakeoffTimeout:
      return "takeoff_timeout";
    case SessionError::kLandTimeout:
      return "land_timeout";
    case SessionError::kEmergencyTimeout:
      return "emergency_timeout";
    case SessionError::kEmergencyClearTimeout:
      return "emergency_clear_timeout";
    case SessionError::kNotInEmergency:
      return "not_in_emergency";
    case SessionError::kUnexpectedLanding:
      return "unexpected_landing";
    case SessionError::kUnexpectedEmergency:
      return "unexpected_emergency";
    case SessionError::kLinkLost:
      return "link_lost";
    case SessionError::kDroneRestarted:
      return "drone_restarted";
  }
  return "unknown";
}

std::string describe_error(const SessionStatus& status) {
  std::string text(to_string(status.error));
  if (status.error == SessionError::kNone) return text;
  if (status.error_key != nullptr) {
    text += ": ";
    text += status.error_key;
  }
  char state[16];
  std::snprintf(state, sizeof state, "0x%08x", static_cast<unsigned>(status.error_state));
  text += " (ctrl_state ";
  text += ctrl_state_name(status.error_ctrl_major);
  text += ", state ";
  text += state;
  // The bits that explain most refusals (docs/protocols/ardrone.md §7 step 7).
  for (const auto& bit : state_bit_names()) {
    if ((bit.mask & (state_bits::kPreflightFaults | state_bits::kNavdataBootstrap)) != 0 &&
        state_bits::has(status.error_state, bit.mask)) {
      text += ' ';
      text += bit.name;
    }
  }
  text += ')';
  return text;
}

}  // namespace quadtrack::ardrone
