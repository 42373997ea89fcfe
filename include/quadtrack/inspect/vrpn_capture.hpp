// Follows the VRPN links in a capture: TCP streams reassembled per flow and
// direction (by sequence number; duplicates and retransmits skipped, holes
// counted), UDP flows matched to their link through the UDP_DESCRIPTION the
// receiving side sent, call-back requests ("lob" datagrams to the server's
// UDP port) parsed, and every message decoded with the VRPN codec through
// the sending side's name tables. Used by quadtrack-inspect and the tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <vector>

#include "quadtrack/inspect/pcap_reader.hpp"
#include "quadtrack/mocap/vrpn_connection_request.hpp"
#include "quadtrack/mocap/vrpn_cookie.hpp"
#include "quadtrack/mocap/vrpn_decoder.hpp"

namespace quadtrack::inspect {

struct VrpnEvent {
  enum class Kind : std::uint8_t {
    kConnectionRequest,  // a lob datagram to the server port (`request`)
    kCookie,             // a side's cookie (`cookie`)
    kMessage,            // an accepted message (`message`)
    kRejected,           // a rejected message or datagram remainder (`error`)
    kStreamFailed,       // a TCP direction cannot be framed any more (`error`)
  };
  Kind kind = Kind::kMessage;
  const CapturedPacket* packet = nullptr;  // the packet that completed the event
  std::size_t link = 0;                    // 0-based, in order of appearance
  Endpoint source;                         // sending side (its TCP endpoint or UDP source)
  Endpoint destination;
  mocap::vrpn::Channel channel = mocap::vrpn::Channel::kTcp;
  bool from_server =
      false;  // sent by the side known to serve (port vrpn_port, or the one called back)
  const mocap::vrpn::Decoded* message = nullptr;
  const mocap::vrpn::CookieInfo* cookie = nullptr;
  mocap::vrpn::ConnectionRequest request;
  mocap::vrpn::Error error = mocap::vrpn::Error::kNone;
};

struct VrpnCaptureCounters {
  std::uint64_t packets = 0;          // packets claimed as VRPN
  std::uint64_t links = 0;            // TCP links followed
  std::uint64_t links_forgotten = 0;  // oldest links dropped to bound memory (then unmatched)
  std::uint64_t connection_requests = 0;
  std::uint64_t bad_connection_requests = 0;
  std::uint64_t tcp_segments = 0;      // with payload
  std::uint64_t tcp_duplicates = 0;    // retransmitted or duplicate bytes skipped (segments)
  std::uint64_t tcp_out_of_order = 0;  // segments held until the hole before them filled
  std::uint64_t tcp_gaps = 0;          // holes never filled (the direction stops there)
  std::uint64_t udp_datagrams = 0;     // matched to a link
  mocap::vrpn::Counters decoder;       // summed over every link and direction
};

class VrpnCapture {
 public:
  using Handler = std::function<void(const VrpnEvent&)>;

  explicit VrpnCapture(std::uint16_t server_port = mocap::vrpn::kDefaultPort);
  ~VrpnCapture();
  VrpnCapture(const VrpnCapture&) = delete;
  VrpnCapture& operator=(const VrpnCapture&) = delete;

  // Returns true if the packet is VRPN (then it was decoded and counted).
  bool feed(const CapturedPacket& packet, const Handler& handler);
  // Reports holes still open at the end of the capture (counted as gaps).
  void finish(const Handler& handler);

  VrpnCaptureCounters counters() const;

 private:
  struct Direction;
  struct Link;
  Link* find_link(const CapturedPacket& packet, bool& forward);
  Link* classify(const CapturedPacket& packet, bool& forward);
  void feed_tcp(Link& link, bool forward, const CapturedPacket& packet, const Handler& handler);
  void feed_udp(Link& link, int receiver, const CapturedPacket& packet, const Handler& handler);
  void drain(Link& link, int side, const CapturedPacket& packet, const Handler& handler);

  std::uint16_t server_port_;
  std::vector<std::unique_ptr<Link>> links_;
  std::vector<Endpoint> callback_listeners_;  // from lob datagrams: where servers will dial
  VrpnCaptureCounters counters_;
};

}  // namespace quadtrack::inspect
