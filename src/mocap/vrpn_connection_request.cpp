#include "quadtrack/mocap/vrpn_connection_request.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>

namespace quadtrack::mocap::vrpn {
namespace {

// The reference server ignores hosts with anything but letters, digits and '.'.
bool acceptable_host(std::string_view host) {
  return !host.empty() && host.size() <= 255 && std::all_of(host.begin(), host.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.';
  });
}

}  // namespace

std::size_t encode_connection_request(std::string_view host, std::uint16_t port,
                                      std::span<std::uint8_t> out) {
  if (!acceptable_host(host) || port < 1024) return 0;
  char digits[8] = {};
  const auto [end, ec] = std::to_chars(digits, digits + sizeof digits, port);
  if (ec != std::errc{}) return 0;
  const std::size_t digit_count = static_cast<std::size_t>(end - digits);
  const std::size_t size = host.size() + 1 + digit_count + 1;
  if (size > out.size()) return 0;
  std::memcpy(out.data(), host.data(), host.size());
  out[host.size()] = ' ';
  std::memcpy(out.data() + host.size() + 1, digits, digit_count);
  out[size - 1] = 0;
  return size;
}

Error parse_connection_request(std::span<const std::uint8_t> datagram, ConnectionRequest& out) {
  std::string_view text(reinterpret_cast<const char*>(datagram.data()), datagram.size());
  if (const auto nul = text.find('\0'); nul != std::string_view::npos) text = text.substr(0, nul);
  const auto space = text.find(' ');
  if (space == std::string_view::npos) return Error::kBadConnectionRequest;
  const std::string_view host = text.substr(0, space);
  const std::string_view number = text.substr(space + 1);
  if (!acceptable_host(host) || number.empty()) return Error::kBadConnectionRequest;
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(number.data(), number.data() + number.size(), value);
  if (ec != std::errc{} || end != number.data() + number.size() || value < 1024 || value > 65535)
    return Error::kBadConnectionRequest;
  out.host = host;
  out.port = static_cast<std::uint16_t>(value);
  return Error::kNone;
}

}  // namespace quadtrack::mocap::vrpn
