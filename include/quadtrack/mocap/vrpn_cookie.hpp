// The 24-byte VRPN cookie each side writes first on the TCP stream
// (docs/protocols/vrpn.md §4): "vrpn: ver. 07.38", two spaces, the log-mode digit, 5 NULs.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "quadtrack/mocap/vrpn_error.hpp"

namespace quadtrack::mocap::vrpn {

inline constexpr std::size_t kCookieSize = 24;
inline constexpr std::string_view kCookieMagic = "vrpn: ver. 07.38";  // what we send
inline constexpr int kMajorVersion = 7;
inline constexpr int kMinorVersion = 38;

// Remote-logging request, byte 18 as an ASCII digit. Clients send kNone.
enum class LogMode : std::uint8_t { kNone = 0, kIncoming = 1, kOutgoing = 2, kBoth = 3 };

using Cookie = std::array<std::uint8_t, kCookieSize>;

Cookie make_cookie(LogMode log_mode = LogMode::kNone);

struct CookieInfo {
  int major = 0;
  int minor = -1;  // -1 if the two minor characters are not digits
  LogMode log_mode = LogMode::kNone;
  // The peer runs another minor version: accepted (as the reference does), worth a warning.
  bool minor_mismatch = false;
};

// Checks the first 24 bytes of `bytes`. kNone: accepted (maybe with
// minor_mismatch). Otherwise kCookieShort, kCookieMagic, kCookieMajorVersion
// or kCookieLogMode, and the link must be dropped.
Error check_cookie(std::span<const std::uint8_t> bytes, CookieInfo& info);

}  // namespace quadtrack::mocap::vrpn
