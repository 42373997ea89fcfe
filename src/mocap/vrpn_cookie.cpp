#include "quadtrack/mocap/vrpn_cookie.hpp"

#include <algorithm>

namespace quadtrack::mocap::vrpn {
namespace {
constexpr std::string_view kPrefix = "vrpn: ver. ";  // then "MM.mm"

bool is_digit(std::uint8_t c) { return c >= '0' && c <= '9'; }
}  // namespace

Cookie make_cookie(LogMode log_mode) {
  Cookie cookie{};  // zero-filled, as the reference's writer
  std::copy(kCookieMagic.begin(), kCookieMagic.end(), cookie.begin());
  cookie[16] = ' ';
  cookie[17] = ' ';
  cookie[18] = static_cast<std::uint8_t>('0' + static_cast<int>(log_mode));
  return cookie;
}

Error check_cookie(std::span<const std::uint8_t> bytes, CookieInfo& info) {
  if (bytes.size() < kCookieSize) return Error::kCookieShort;
  if (!std::equal(kPrefix.begin(), kPrefix.end(), bytes.begin())) return Error::kCookieMagic;
  // The reference compares up to and including the last '.': "vrpn: ver. 07."
  const std::size_t major_at = kPrefix.size();
  if (!is_digit(bytes[major_at]) || !is_digit(bytes[major_at + 1]) || bytes[major_at + 2] != '.')
    return Error::kCookieMagic;
  const int major = (bytes[major_at] - '0') * 10 + (bytes[major_at + 1] - '0');
  if (major != kMajorVersion) return Error::kCookieMajorVersion;
  const std::uint8_t mode = bytes[18];
  if (mode < '0' || mode > '3') return Error::kCookieLogMode;
  CookieInfo result;
  result.major = major;
  const std::size_t minor_at = major_at + 3;
  if (is_digit(bytes[minor_at]) && is_digit(bytes[minor_at + 1]))
    result.minor = (bytes[minor_at] - '0') * 10 + (bytes[minor_at + 1] - '0');
  result.minor_mismatch = result.minor != kMinorVersion;
  result.log_mode = static_cast<LogMode>(mode - '0');
  info = result;
  return Error::kNone;
}

}  // namespace quadtrack::mocap::vrpn
