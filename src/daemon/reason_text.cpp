#include "quadtrack/daemon/reason_text.hpp"

#include <cstdio>

namespace quadtrack::daemon {

const char* shown_state(SupervisorState state, const ardrone::SessionStatus& session) noexcept {
  const bool motion = session.link == ardrone::LinkState::kReady && !session.degraded;
  if (state == SupervisorState::kFlying && !motion) return "link_recovering";
  return to_string(state);
}

std::size_t describe_reason(TransitionReason reason, const ardrone::SessionStatus& session,
                            char* buffer, std::size_t size) noexcept {
  if (buffer == nullptr || size == 0) return 0;
  const char* name = to_string(reason);
  int n = 0;
  switch (reason) {
    case TransitionReason::kConfigNotAcknowledged:
      n = std::snprintf(buffer, size, "%s: %s", name,
                        session.config_failed_key != nullptr ? session.config_failed_key
                                                             : "unknown key");
      break;
    case TransitionReason::kLinkRecovering: {
      // What the link is doing now: connecting, configuring, or ready but
      // navdata late (degraded).
      const std::string_view link = ardrone::to_string(session.link);
      n = std::snprintf(buffer, size, "%s: %.*s%s", name, static_cast<int>(link.size()),
                        link.data(), session.degraded ? ", navdata late" : "");
      break;
    }
    case TransitionReason::kNotFlying:
      n = std::snprintf(buffer, size, "%s: take off first", name);
      break;
    default:
      n = std::snprintf(buffer, size, "%s", name);
      break;
  }
  if (n < 0) {
    buffer[0] = '\0';
    return 0;
  }
  return static_cast<std::size_t>(n) < size ? static_cast<std::size_t>(n) : size - 1;
}

}  // namespace quadtrack::daemon
