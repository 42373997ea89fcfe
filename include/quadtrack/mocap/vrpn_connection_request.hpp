// The call-back connection request (docs/protocols/vrpn.md §2): the client sends the ASCII
// text "<client-ip> <tcp-listen-port>" and one NUL to the server's UDP port
// 3883; the server dials that address back over TCP.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "quadtrack/mocap/vrpn_error.hpp"

namespace quadtrack::mocap::vrpn {

inline constexpr std::uint16_t kDefaultPort = 3883;

struct ConnectionRequest {
  std::string_view host;  // view into the datagram
  std::uint16_t port = 0;
};

// Writes "<host> <port>\0" into `out`; returns its size, or 0 if it does not
// fit or `host` is not acceptable to the reference server (letters, digits
// and '.' only, non-empty).
std::size_t encode_connection_request(std::string_view host, std::uint16_t port,
                                      std::span<std::uint8_t> out);

// Parses as the reference server does: "word space integer", host of letters,
// digits and '.', port 1024..65535 (lower ports are ignored by the reference).
// The trailing NUL is optional. kBadConnectionRequest otherwise.
Error parse_connection_request(std::span<const std::uint8_t> datagram, ConnectionRequest& out);

}  // namespace quadtrack::mocap::vrpn
