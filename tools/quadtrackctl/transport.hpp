// quadtrackctl's way to quadtrackd: one request, one reply line. `land` and
// `emergency` go over the urgent datagram socket beside the control socket
// (control_socket.hpp), which no number of stream clients can fill; the
// others over the stream socket, retried while the daemon is busy (too many
// clients). Errors are printed here; the return is quadtrackctl's exit code.
#pragma once

#include <string>

#include "quadtrack/daemon/io/control_protocol.hpp"

namespace quadtrackctl {

inline constexpr int kExitUsage = 64;         // EX_USAGE
inline constexpr int kExitUnavailable = 69;   // EX_UNAVAILABLE
inline constexpr int kExitNoPermission = 77;  // EX_NOPERM

// Sends `request` to the daemon on `socket` and fills `reply` (without the
// newline). 0, or the exit code after printing why.
int exchange(const std::string& socket, const quadtrack::daemon::OperatorRequest& request,
             std::string& reply);

}  // namespace quadtrackctl
