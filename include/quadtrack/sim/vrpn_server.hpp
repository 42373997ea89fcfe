// The simulator's VRPN tracker server. It speaks the protocol as the
// reference library's vrpn_Connection does (docs/protocols/vrpn.md), so that the project's
// client and the reference's own clients (vrpn_print_devices) can read it:
//   - call-back mode: connection requests on UDP `port`; it dials the client
//     back, exchanges cookies, sends its UDP_DESCRIPTION and names, and sends
//     reports over a connected UDP socket once the client's UDP_DESCRIPTION
//     has arrived (the first reports go over TCP); an ICMP rejection of that
//     UDP flow drops the link, as in the reference;
//   - TCP-only mode: clients connect to TCP `port` and get everything on TCP;
//   - registers its names in the reference's order, learns and describes back
//     the peer's names, answers pings with pongs, packs one report cycle per
//     datagram (at most 1472 bytes).
// Poses come from a caller-supplied source in the world frame and are
// published in the configured mocap frame, with optional noise and dropouts.
//
// Threading: every call on the io_context's thread (or while it is not running).
#pragma once

#include <asio/io_context.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "quadtrack/mocap/frames.hpp"
#include "quadtrack/mocap/vrpn_error.hpp"
#include "quadtrack/sim/link_faults.hpp"
#include "quadtrack/sim/vrpn_server_settings.hpp"

namespace quadtrack::sim {

// The current world pose of one sensor; nullopt: not tracked now (no report).
using MocapPoseSource = std::function<std::optional<mocap::WorldPose>(std::int32_t sensor)>;

struct VrpnServerCounters {
  std::uint64_t requests = 0;          // call-back requests received
  std::uint64_t requests_ignored = 0;  // malformed, foreign address, or link limit
  std::uint64_t callbacks_failed = 0;  // could not dial the client back
  std::uint64_t links = 0;             // links that exchanged cookies
  std::uint64_t links_tcp_only = 0;
  std::uint64_t links_closed = 0;       // by the peer or by an error
  std::uint64_t drops_udp_error = 0;    // closed because the UDP flow was rejected (ICMP)
  std::uint64_t drops_slow_reader = 0;  // closed because its TCP output backed up
  std::uint64_t cycles = 0;             // report cycles
  std::uint64_t dropped_reports = 0;    // reports skipped by dropout injection
  std::uint64_t reports_udp = 0;
  std::uint64_t reports_tcp = 0;
  std::uint64_t datagrams = 0;
  std::uint64_t pings_answered = 0;
  std::uint64_t names_learned = 0;  // names a peer described that we registered and described back
  std::uint64_t spoofed_datagrams = 0;  // forged reports sent from the spoof address
  mocap::vrpn::ErrorCounts rejected;    // what the links' decoders refused
  LinkFaultCounters udp_faults;         // what the faults on the UDP reports did
};

namespace detail {
class ServerCore;
}

class VrpnServer {
 public:
  // Binds the TCP listener and the UDP request socket to the same port
  // (throws std::system_error naming the address if that fails).
  VrpnServer(asio::io_context& io, VrpnServerSettings settings);
  ~VrpnServer();
  VrpnServer(const VrpnServer&) = delete;
  VrpnServer& operator=(const VrpnServer&) = delete;

  // The pose of every tracker, or of one (false: no such tracker). Without a
  // source a tracker reports the identity pose at the origin.
  void set_pose_source(MocapPoseSource source);
  bool set_pose_source(std::string_view tracker, MocapPoseSource source);

  void start();  // accept, answer requests, publish at rate_hz
  void stop();   // close every link and socket

  std::uint16_t port() const;  // the bound port (useful with port 0)
  std::size_t link_count() const;
  // Fault injection: closes every link, as if the server had restarted.
  void drop_links();
  // Faults on the UDP report datagrams (set before start(); sim_faults.hpp),
  // and whether they act now. TCP links are not affected.
  void set_udp_faults(const LinkFaultSettings& faults, std::uint64_t seed);
  void set_udp_faults_active(bool active);
  // Each report cycle also sends every UDP link a forged report, displaced by
  // `offset_m` (world frame), from `address` (the server's port number there,
  // or any free port: on the server's own address another port than its
  // link's), numbered `seqno_ahead` past the link's next seqno; nullopt stops
  // it. With `same_port` they go out of the link's own socket instead (its
  // address and port: what only a frame check against the drone can tell),
  // sent before the cycle's true datagram, so that they win the seqno race.
  // The offset grows linearly to `offset_m` over `ramp_s` (0: at once).
  // Throws std::system_error if the address cannot be bound.
  void set_spoof(const std::optional<std::string>& address, const Eigen::Vector3d& offset_m,
                 std::uint32_t seqno_ahead = 0, bool same_port = false, double ramp_s = 0);

  VrpnServerCounters counters() const;
  const VrpnServerSettings& settings() const;

 private:
  std::shared_ptr<detail::ServerCore> core_;
};

}  // namespace quadtrack::sim
