// A VRPN tracker named as VRPN users write it: `drone1@host`, `drone1@host:port`
// (call-back mode, reports over UDP) or `drone1@tcp://host:port` /
// `drone1@tcp:host:port` (TCP-only mode: one stream to the server's port, the
// right choice behind NAT or a host firewall).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace quadtrack::mocap {

inline constexpr std::uint16_t kVrpnDefaultPort = 3883;
// The reference library limits names to 100 bytes including the NUL.
inline constexpr std::size_t kVrpnMaxNameLength = 99;

enum class ConnectionMode {
  kCallback,  // client listens, asks over UDP to be called back; reports on UDP
  kTcpOnly,   // client connects to the server's port; everything on that TCP stream
};

const char* to_string(ConnectionMode mode);

struct TrackerAddress {
  std::string name;  // the device (sender) name, e.g. the rigid body "drone1"
  std::string host;  // IPv4 address or host name of the server
  std::uint16_t port = kVrpnDefaultPort;
  ConnectionMode mode = ConnectionMode::kCallback;

  // Back to the VRPN spelling (`name@host:port` or `name@tcp://host:port`).
  std::string to_string() const;
};

struct TrackerAddressResult {
  TrackerAddress address;
  std::string error;  // empty when the text parsed
  bool ok() const { return error.empty(); }
};

// Parses the VRPN spelling. Schemes other than `tcp` / `x-vrpn` (the
// reference's explicit call-back scheme) are refused with a reason.
TrackerAddressResult parse_tracker_address(std::string_view text);

}  // namespace quadtrack::mocap
