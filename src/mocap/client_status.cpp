#include "quadtrack/mocap/client_status.hpp"

namespace quadtrack::mocap {

const char* to_string(LinkState state) {
  switch (state) {
    case LinkState::kStopped:
      return "stopped";
    case LinkState::kBackoff:
      return "backoff";
    case LinkState::kRequesting:
      return "requesting";
    case LinkState::kConnecting:
      return "connecting";
    case LinkState::kHandshake:
      return "handshake";
    case LinkState::kLinked:
      return "linked";
  }
  return "unknown";
}

const char* to_string(DropReason reason) {
  switch (reason) {
    case DropReason::kClosed:
      return "closed";
    case DropReason::kConnectFailed:
      return "connect_failed";
    case DropReason::kTimeout:
      return "timeout";
    case DropReason::kProtocol:
      return "protocol";
    case DropReason::kWriteOverflow:
      return "write_overflow";
    case DropReason::kCount:
      break;
  }
  return "unknown";
}

}  // namespace quadtrack::mocap
