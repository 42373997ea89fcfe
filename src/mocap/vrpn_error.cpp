#include "quadtrack/mocap/vrpn_error.hpp"

namespace quadtrack::mocap::vrpn {

std::string_view to_string(Error error) {
  switch (error) {
    case Error::kNone:
      return "none";
    case Error::kCookieShort:
      return "cookie_short";
    case Error::kCookieMagic:
      return "cookie_magic";
    case Error::kCookieMajorVersion:
      return "cookie_major_version";
    case Error::kCookieLogMode:
      return "cookie_log_mode";
    case Error::kTruncatedHeader:
      return "truncated_header";
    case Error::kLengthTooSmall:
      return "length_too_small";
    case Error::kLengthTooLarge:
      return "length_too_large";
    case Error::kTruncatedMessage:
      return "truncated_message";
    case Error::kUnknownSystemType:
      return "unknown_system_type";
    case Error::kBadDescription:
      return "bad_description";
    case Error::kIdOutOfRange:
      return "id_out_of_range";
    case Error::kBadUdpDescription:
      return "bad_udp_description";
    case Error::kBadLogDescription:
      return "bad_log_description";
    case Error::kBadConnectionRequest:
      return "bad_connection_request";
    case Error::kUndescribedType:
      return "undescribed_type";
    case Error::kUndescribedSender:
      return "undescribed_sender";
    case Error::kBadTrackerSize:
      return "bad_tracker_size";
    case Error::kNonFinite:
      return "non_finite";
    case Error::kCount:
      break;
  }
  return "unknown";
}

}  // namespace quadtrack::mocap::vrpn
