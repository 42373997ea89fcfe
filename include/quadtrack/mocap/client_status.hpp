// What the VRPN client reports about its link: its state, why links ended,
// its counters and the trackers the server reported that nobody reads. Pure
// (no sockets), so that the daemon's core watches the link without the
// client's Asio.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "quadtrack/mocap/vrpn_error.hpp"

namespace quadtrack::mocap {

enum class LinkState : std::uint8_t {
  kStopped,
  kBackoff,     // waiting before the next attempt
  kRequesting,  // call-back: listening, sending connection requests
  kConnecting,  // TCP-only: connecting to the server
  kHandshake,   // TCP up, waiting for the server's cookie
  kLinked,      // cookies exchanged: reports flow
};
const char* to_string(LinkState state);

// Why a link ended.
enum class DropReason : std::uint8_t {
  kClosed,         // the server closed TCP (or it failed)
  kConnectFailed,  // TCP-only: connection refused or unreachable
  kTimeout,        // handshake or link silence timeout
  kProtocol,       // bad cookie, or an unframeable TCP stream
  kWriteOverflow,  // our own output could not be queued
  kCount
};
inline constexpr std::size_t kDropReasonCount = static_cast<std::size_t>(DropReason::kCount);
const char* to_string(DropReason reason);

struct ClientCounters {
  std::uint64_t poses = 0;            // reports published to a subscription
  std::uint64_t reports_ignored = 0;  // tracker reports of other trackers or sensors
  std::uint64_t velocity_reports = 0;
  std::uint64_t acceleration_reports = 0;
  std::uint64_t tcp_messages = 0;  // accepted messages per channel
  std::uint64_t udp_messages = 0;
  std::uint64_t datagrams = 0;
  std::uint64_t bytes_tcp = 0;
  std::uint64_t rejected_source = 0;  // datagrams or call-back connections not from the server
  // Datagrams from the server's address but another port than the one this
  // link's first valid datagram came from: refused, never decoded.
  std::uint64_t udp_foreign = 0;
  std::uint64_t rejected_pose = 0;  // reports the frame conversion refused (zero quaternion)
  vrpn::ErrorCounts rejected;       // codec rejections by reason
  std::uint64_t udp_lost = 0;       // UDP messages missing from sequence gaps
  std::uint64_t udp_out_of_order = 0;
  std::uint64_t udp_jumps = 0;      // seqnos far ahead: distrusted, dropped (vrpn_decoder.hpp)
  std::uint64_t late_reports = 0;   // reports of late or duplicated UDP datagrams: dropped
  std::uint64_t requests_sent = 0;  // call-back connection requests
  std::uint64_t links = 0;          // links that completed the cookie exchange
  std::uint64_t reconnects = 0;     // links after the first
  std::array<std::uint64_t, kDropReasonCount> drops{};
  std::uint64_t pings_sent = 0;
  std::uint64_t pongs_received = 0;
  std::uint64_t pings_answered = 0;  // the server's pings we answered with a pong
  std::uint64_t minor_version_mismatch = 0;

  std::uint64_t rejected_total() const {
    return rejected.total() + rejected_source + udp_foreign + rejected_pose;
  }
  std::uint64_t drop(DropReason reason) const { return drops[static_cast<std::size_t>(reason)]; }
};

// The (tracker, sensor) pairs the server reported on the current link that
// no subscription reads, the first kMax of them: what to name in a warning
// when the configured tracker never reports (a misspelt name, a wrong sensor).
struct IgnoredTrackers {
  static constexpr std::size_t kMax = 8;
  static constexpr std::size_t kNameBytes = 48;  // longer names are cut (and NUL-terminated)
  struct Entry {
    char name[kNameBytes] = {};
    std::int32_t sensor = 0;
  };
  std::array<Entry, kMax> entries{};
  std::size_t count = 0;
  bool more = false;  // further pairs were seen that do not fit
};

}  // namespace quadtrack::mocap
