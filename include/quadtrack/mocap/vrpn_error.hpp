// Why the VRPN codec rejected some input. Every rejection is counted by the
// decoder that saw it (ErrorCounts); nothing in the codec throws.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace quadtrack::mocap::vrpn {

enum class Error : std::uint8_t {
  kNone = 0,
  // cookie (24-byte version handshake)
  kCookieShort,         // fewer than 24 bytes
  kCookieMagic,         // does not start with "vrpn: ver. "
  kCookieMajorVersion,  // "vrpn: ver. NN." with NN != 07: the link must be dropped
  kCookieLogMode,       // byte 18 is not '0'..'3'
  // framing
  kTruncatedHeader,   // fewer than 24 bytes left in a datagram
  kLengthTooSmall,    // header length < 24
  kLengthTooLarge,    // header length above the decoder's limit (absurd; never allocated)
  kTruncatedMessage,  // the datagram ends inside the message (its length lies)
  // system messages (negative type)
  kUnknownSystemType,     // type below -5
  kBadDescription,        // sender/type description: bad name length, no NUL, empty or too long
  kIdOutOfRange,          // a described id is negative or beyond the table's capacity
  kBadUdpDescription,     // port not 1..65535 or host not a NUL-terminated printable string
  kBadLogDescription,     // log description lengths do not match the payload
  kBadConnectionRequest,  // the "<host> <port>\0" datagram sent to port 3883
  // user messages (type >= 0)
  kUndescribedType,    // type id not (yet) described by the peer: dropped, as the reference does
  kUndescribedSender,  // sender id not (yet) described by the peer
  kBadTrackerSize,     // Pos_Quat payload not 64 bytes, Velocity/Acceleration not 72
  kNonFinite,          // NaN or infinity in a tracker payload
  kCount
};

inline constexpr std::size_t kErrorCount = static_cast<std::size_t>(Error::kCount);

// Stable snake_case name ("length_too_large"), for logs and counters.
std::string_view to_string(Error error);

// Rejections by reason.
struct ErrorCounts {
  std::array<std::uint64_t, kErrorCount> by_reason{};
  void add(Error error) {
    if (error != Error::kNone && error < Error::kCount)
      ++by_reason[static_cast<std::size_t>(error)];
  }
  std::uint64_t operator[](Error error) const { return by_reason[static_cast<std::size_t>(error)]; }
  std::uint64_t total() const {
    std::uint64_t sum = 0;
    for (const auto n : by_reason) sum += n;
    return sum;
  }
};

}  // namespace quadtrack::mocap::vrpn
