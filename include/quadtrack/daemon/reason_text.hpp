// The operator's words for a supervisor reason: the reason's name, and what
// the session knows about it, e.g. "config_not_acknowledged:
// control:euler_angle_max", "link_recovering: configuring", "not_flying: take
// off first". The flight thread writes them into fixed buffers (reply
// verdicts, status), so nothing here allocates.
#pragma once

#include <cstddef>

#include "quadtrack/ardrone/session/session_status.hpp"
#include "quadtrack/daemon/supervisor.hpp"

namespace quadtrack::daemon {

// The state the operator is shown: the supervisor's, except that flying
// while the session can send only hover (navdata late: degraded; or not
// ready) reads "link_recovering", never "flying".
const char* shown_state(SupervisorState state, const ardrone::SessionStatus& session) noexcept;

// Writes the text for `reason` (with the session's detail where it has one)
// into `buffer`, NUL-terminated; returns the length.
std::size_t describe_reason(TransitionReason reason, const ardrone::SessionStatus& session,
                            char* buffer, std::size_t size) noexcept;

}  // namespace quadtrack::daemon
