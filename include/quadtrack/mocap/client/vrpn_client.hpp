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

#include <asio/io_context.hpp>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/common/datagram_tap.hpp"
#include "quadtrack/mocap/client_settings.hpp"
#include "quadtrack/mocap/client_status.hpp"
#include "quadtrack/mocap/tracked_pose.hpp"

namespace quadtrack::mocap {

namespace detail {
class ClientImpl;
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
  std::shared_ptr<detail::ClientImpl> impl_;
};

}  // namespace quadtrack::mocap
