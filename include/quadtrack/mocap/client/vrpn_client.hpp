// The VRPN tracker client over Asio. It keeps one link to the server alive
// (call-back mode with reports over UDP, or TCP-only), decodes every report
// with the codec, converts the poses of the subscribed (tracker, sensor)
// pairs to the world frame once, here, and publishes each into a latest-value
// slot that the control loop reads every tick without blocking.
//
// It always drains TCP, answers the server's pings, pings it for liveness,
// accepts packets only from the configured server address, and after the
// link is lost (server gone, or dropped because a firewall's ICMP rejection
// reached it) it reconnects with back-off and rebuilds the name tables.
//
// Threading: construct, start(), stop() and destroy on the io_context's
// thread (or while it is not running). latest(), status(), counters() and
// state() may be called from any thread at any time.
#pragma once

#include <array>
#include <asio/io_context.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/common/datagram_tap.hpp"
#include "quadtrack/mocap/client/client_settings.hpp"
#include "quadtrack/mocap/vrpn_error.hpp"
#include "quadtrack/mocap/vrpn_message.hpp"

namespace quadtrack::mocap {

// One pose of a subscribed tracker sensor, in the world frame W.
struct TrackedPose {
  std::array<double, 3> position{0, 0, 0};        // m, in W
  std::array<double, 4> orientation{0, 0, 0, 1};  // x, y, z, w; body in W, w >= 0
  double yaw = 0;                                 // rad, (-pi, pi], counter-clockwise about z
  std::int32_t sensor = 0;
  vrpn::Channel channel = vrpn::Channel::kUdp;  // how it arrived
  vrpn::TimeValue server_time;                  // the header's time: the server's clock
  TimePoint receive_time{};                     // monotonic clock when it was read
  double rate_hz = 0;          // measured report rate of this subscription (0 until known)
  std::uint64_t sequence = 0;  // 1, 2, ... per subscription since construction
};

struct PoseStatus {
  bool valid = false;  // a pose has arrived
  bool stale = true;   // none, or older than stale_ms
  double age_s = 0;    // now - receive_time
  double rate_hz = 0;
};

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

namespace detail {
class ClientCore;
}

class VrpnClient {
 public:
  // Validates the settings (throws std::invalid_argument for no subscription
  // or a bad address); allocates everything; opens no socket yet.
  VrpnClient(asio::io_context& io, ClientSettings settings);
  ~VrpnClient();
  VrpnClient(const VrpnClient&) = delete;
  VrpnClient& operator=(const VrpnClient&) = delete;

  void start();
  void stop();

  const ClientSettings& settings() const;
  std::size_t subscription_count() const;

  // The newest pose of subscription `index`; false if none yet (or no such index).
  bool latest(std::size_t index, TrackedPose& out) const;
  PoseStatus status(std::size_t index, TimePoint now = Clock::now()) const;
  // Called on the io thread for every published pose (set before start()).
  void on_pose(std::function<void(std::size_t index, const TrackedPose&)> callback);
  // Reports every UDP report datagram in, every TCP payload in and out and
  // every call-back connection request out, with the real addresses, to
  // `tap` (on the io thread; nullptr: none). Set before start(); the tap must
  // outlive the client.
  void set_tap(DatagramTap* tap);

  ClientCounters counters() const;
  IgnoredTrackers ignored_trackers() const;  // any thread; emptied when a link starts
  LinkState state() const;
  // Local ports of the current attempt (0 if none): the call-back listener and
  // the UDP report socket.
  std::uint16_t tcp_listen_port() const;
  std::uint16_t udp_port() const;

  // Test and fault-injection hook (io thread only): closes the UDP report
  // socket of the current call-back link and keeps TCP up, as a host firewall
  // that starts rejecting the port would. The kernel answers the server's
  // next datagram with ICMP port-unreachable, the server drops the link
  // (docs/protocols/vrpn.md §12), and the client reconnects with a fresh UDP socket.
  // Returns false (and does nothing) without an open UDP socket.
  bool inject_udp_unreachable();

 private:
  std::shared_ptr<detail::ClientCore> core_;
};

}  // namespace quadtrack::mocap
