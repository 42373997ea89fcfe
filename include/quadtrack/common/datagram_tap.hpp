// A tap on the wire: the components that own sockets (the AR.Drone session,
// the VRPN client) report every datagram and TCP payload they send or receive
// to an optional tap, with the real addresses and the receive time. The
// daemon's pcap recorder is one; tests can be another. A tap is called on the
// socket owner's thread and must not block: copy the bytes into a bounded
// ring and return.
#pragma once

#include <cstdint>
#include <span>

#include "quadtrack/common/clock.hpp"

namespace quadtrack {

enum class TapTransport : std::uint8_t { kUdp, kTcp };
enum class TapDirection : std::uint8_t { kIn, kOut };

// IPv4 endpoint in host byte order (the project is IPv4: drone and mocap).
struct TapEndpoint {
  std::uint32_t address = 0;
  std::uint16_t port = 0;
};

struct TapRecord {
  TapTransport transport = TapTransport::kUdp;
  TapDirection direction = TapDirection::kIn;
  TapEndpoint source;
  TapEndpoint destination;
  TimePoint time{};                  // receive time (kernel timestamp where known) or send time
  std::span<const std::uint8_t> payload;  // valid only during the call
};

class DatagramTap {
 public:
  virtual ~DatagramTap() = default;
  virtual void on_datagram(const TapRecord& record) noexcept = 0;
};

}  // namespace quadtrack
