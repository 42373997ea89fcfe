#include "quadtrack/inspect/vrpn_capture.hpp"

#include <algorithm>
#include <charconv>
#include <optional>
#include <string_view>

#include "quadtrack/mocap/vrpn_stream.hpp"

namespace quadtrack::inspect {
namespace {

namespace vrpn = mocap::vrpn;

constexpr std::string_view kCookiePrefix = "vrpn: ver. ";
// Out-of-order bytes held per direction before a hole is declared permanent.
constexpr std::size_t kMaxHeldBytes = 1 << 20;
// Links kept (about 0.5 MB each): beyond this the oldest closed one is
// forgotten, so that a long capture of reconnects stays bounded.
constexpr std::size_t kMaxLinks = 64;

bool starts_like_cookie(std::span<const std::uint8_t> payload) {
  const std::size_t n = std::min(payload.size(), kCookiePrefix.size());
  return n > 0 && std::equal(payload.begin(), payload.begin() + static_cast<std::ptrdiff_t>(n),
                             kCookiePrefix.begin());
}

// "a.b.c.d" -> host-order address; 0 (a wildcard when matching) otherwise.
std::uint32_t parse_ipv4(std::string_view text) {
  std::uint32_t address = 0;
  const char* p = text.data();
  const char* end = text.data() + text.size();
  for (int i = 0; i < 4; ++i) {
    unsigned part = 0;
    const auto [next, ec] = std::from_chars(p, end, part);
    if (ec != std::errc{} || part > 255) return 0;
    address = address << 8 | part;
    p = next;
    if (i < 3) {
      if (p == end || *p != '.') return 0;
      ++p;
    }
  }
  return p == end ? address : 0;
}

bool matches(const Endpoint& pattern, const Endpoint& endpoint) {
  return pattern.port == endpoint.port && (pattern.ipv4 == 0 || pattern.ipv4 == endpoint.ipv4);
}

void add(vrpn::Counters& sum, const vrpn::Counters& c) {
  sum.messages += c.messages;
  for (std::size_t i = 0; i < sum.by_kind.size(); ++i) sum.by_kind[i] += c.by_kind[i];
  sum.tcp_messages += c.tcp_messages;
  sum.udp_messages += c.udp_messages;
  sum.datagrams += c.datagrams;
  sum.redescriptions += c.redescriptions;
  sum.udp_lost += c.udp_lost;
  sum.udp_out_of_order += c.udp_out_of_order;
  sum.udp_jumps += c.udp_jumps;
  sum.udp_resyncs += c.udp_resyncs;
  for (std::size_t i = 0; i < sum.rejected.by_reason.size(); ++i)
    sum.rejected.by_reason[i] += c.rejected.by_reason[i];
}

}  // namespace

struct VrpnCapture::Direction {
  vrpn::LinkDecoder decoder;
  std::optional<vrpn::StreamReader> stream;
  bool started = false;              // the first sequence number is known
  std::optional<std::uint32_t> isn;  // from the SYN, if seen
  std::uint32_t next_seq = 0;
  std::map<std::uint32_t, std::vector<std::uint8_t>> held;  // by offset from next_seq at arrival
  std::size_t held_bytes = 0;
  bool stopped = false;  // a permanent hole or an unframeable stream
};

struct VrpnCapture::Link {
  std::size_t index = 0;
  Endpoint a, b;         // a: the side that opened the connection (or was seen first)
  int server_side = -1;  // 0 = a, 1 = b, -1 not known yet
  Direction side[2];     // side[0]: bytes sent by a
  std::optional<Endpoint> udp_receiver[2];  // where side i receives UDP (its UDP_DESCRIPTION)
  bool fin[2] = {false, false};
  bool closed = false;  // both FINs or a RST: a new SYN on these ports is a new link
  Endpoint endpoint(int i) const { return i == 0 ? a : b; }
};

VrpnCapture::VrpnCapture(std::uint16_t server_port) : server_port_(server_port) {}
VrpnCapture::~VrpnCapture() = default;

VrpnCapture::Link* VrpnCapture::find_link(const CapturedPacket& packet, bool& forward) {
  for (auto it = links_.rbegin(); it != links_.rend(); ++it) {  // newest first: ports get reused
    Link& link = **it;
    if (link.a == packet.source && link.b == packet.destination) {
      forward = true;
      return &link;
    }
    if (link.b == packet.source && link.a == packet.destination) {
      forward = false;
      return &link;
    }
  }
  return nullptr;
}

VrpnCapture::Link* VrpnCapture::classify(const CapturedPacket& packet, bool& forward) {
  const bool syn = (packet.tcp_flags & tcp_flags::kSyn) != 0;
  const bool ack = (packet.tcp_flags & tcp_flags::kAck) != 0;
  int server = -1;  // 0: the packet's source serves, 1: its destination
  if (packet.source.port == server_port_) server = 0;
  if (packet.destination.port == server_port_) server = 1;
  for (const auto& listener : callback_listeners_) {  // the client listens, the server dials
    if (matches(listener, packet.destination)) server = 0;
    if (matches(listener, packet.source)) server = 1;
  }
  if (server < 0 && !starts_like_cookie(packet.payload)) return nullptr;
  if (server < 0 && !syn && packet.payload.empty()) return nullptr;
  auto link = std::make_unique<Link>();
  link->index = counters_.links;
  // The opener is a: the SYN's source, the SYN-ACK's destination.
  forward = !(syn && ack);
  link->a = forward ? packet.source : packet.destination;
  link->b = forward ? packet.destination : packet.source;
  if (server >= 0) link->server_side = (server == 0) == forward ? 0 : 1;
  if (links_.size() >= kMaxLinks) {
    auto victim =
        std::find_if(links_.begin(), links_.end(), [](const auto& l) { return l->closed; });
    if (victim == links_.end()) victim = links_.begin();
    // Its messages and rejections stay in the totals (counters() sums the kept links).
    for (const auto& dir : (*victim)->side) add(counters_.decoder, dir.decoder.counters());
    links_.erase(victim);
    ++counters_.links_forgotten;
  }
  links_.push_back(std::move(link));
  ++counters_.links;
  return links_.back().get();
}

bool VrpnCapture::feed(const CapturedPacket& packet, const Handler& handler) {
  if (packet.transport == Transport::kTcp) {
    bool forward = true;
    Link* link = find_link(packet, forward);
    const bool new_syn =
        (packet.tcp_flags & tcp_flags::kSyn) != 0 && (packet.tcp_flags & tcp_flags::kAck) == 0;
    if (link != nullptr && new_syn) {
      // A SYN with another initial sequence number reuses the ports: a new link.
      // (The same one again is a retransmitted SYN.)
      const auto& isn = link->side[forward ? 0 : 1].isn;
      if (link->closed || (isn && *isn != packet.tcp_sequence)) link = nullptr;
    }
    if (link == nullptr) link = classify(packet, forward);
    if (link == nullptr) return false;
    ++counters_.packets;
    feed_tcp(*link, forward, packet, handler);
    return true;
  }
  if (packet.destination.port == server_port_) {  // a call-back request
    ++counters_.packets;
    VrpnEvent event;
    event.packet = &packet;
    event.source = packet.source;
    event.destination = packet.destination;
    event.channel = vrpn::Channel::kUdp;
    event.error = vrpn::parse_connection_request(packet.payload, event.request);
    if (event.error != vrpn::Error::kNone) {
      ++counters_.bad_connection_requests;
      event.kind = VrpnEvent::Kind::kRejected;
    } else {
      ++counters_.connection_requests;
      event.kind = VrpnEvent::Kind::kConnectionRequest;
      const Endpoint listener{parse_ipv4(event.request.host), event.request.port};
      if (std::find(callback_listeners_.begin(), callback_listeners_.end(), listener) ==
          callback_listeners_.end())
        callback_listeners_.push_back(listener);
    }
    event.link = counters_.links;  // the link it asks for (if the server answers)
    handler(event);
    return true;
  }
  for (auto it = links_.rbegin(); it != links_.rend(); ++it) {
    Link& link = **it;
    for (int receiver = 0; receiver < 2; ++receiver) {
      if (link.udp_receiver[receiver] &&
          matches(*link.udp_receiver[receiver], packet.destination)) {
        ++counters_.packets;
        feed_udp(link, receiver, packet, handler);
        return true;
      }
    }
  }
  return false;
}

void VrpnCapture::feed_tcp(Link& link, bool forward, const CapturedPacket& packet,
                           const Handler& handler) {
  const int side = forward ? 0 : 1;
  Direction& dir = link.side[side];
  if ((packet.tcp_flags & tcp_flags::kFin) != 0) link.fin[side] = true;
  if ((packet.tcp_flags & tcp_flags::kRst) != 0 || (link.fin[0] && link.fin[1])) link.closed = true;
  if ((packet.tcp_flags & tcp_flags::kSyn) != 0) {
    if (!dir.isn) {
      dir.isn = packet.tcp_sequence;
      dir.started = true;
      dir.next_seq = packet.tcp_sequence + 1;
    }
    return;
  }
  if (packet.payload.empty() || dir.stopped) return;
  ++counters_.tcp_segments;
  if (!dir.started) {  // the capture began after the SYN
    dir.started = true;
    dir.next_seq = packet.tcp_sequence;
  }
  if (!dir.stream) {
    vrpn::StreamSettings settings;
    settings.expect_cookie = starts_like_cookie(packet.payload);
    dir.stream.emplace(dir.decoder, settings);
  }
  auto bytes = packet.payload;
  const auto offset = static_cast<std::int32_t>(packet.tcp_sequence - dir.next_seq);
  if (offset < 0) {
    const auto seen = static_cast<std::size_t>(-static_cast<std::int64_t>(offset));
    ++counters_.tcp_duplicates;
    if (seen >= bytes.size()) return;
    bytes = bytes.subspan(seen);
  } else if (offset > 0) {  // a hole before it: hold until it fills
    ++counters_.tcp_out_of_order;
    // A retransmitted copy replaces the one held: count its bytes once.
    std::vector<std::uint8_t>& slot = dir.held[packet.tcp_sequence];
    dir.held_bytes -= slot.size();
    slot.assign(bytes.begin(), bytes.end());
    dir.held_bytes += slot.size();
    if (dir.held_bytes > kMaxHeldBytes) {
      ++counters_.tcp_gaps;
      dir.stopped = true;
      dir.held.clear();
    }
    return;
  }
  std::vector<std::uint8_t> pending;  // only used when held segments follow
  auto deliver = [&](std::span<const std::uint8_t> data) {
    dir.next_seq += static_cast<std::uint32_t>(data.size());
    while (!data.empty() && !dir.stopped) {
      data = data.subspan(dir.stream->feed(data));
      drain(link, side, packet, handler);
    }
  };
  deliver(bytes);
  // Held segments that now continue the stream.
  for (bool progress = true; progress && !dir.held.empty() && !dir.stopped;) {
    progress = false;
    for (auto it = dir.held.begin(); it != dir.held.end(); ++it) {
      const auto at = static_cast<std::int32_t>(it->first - dir.next_seq);
      if (at > 0) continue;
      pending = std::move(it->second);
      dir.held_bytes -= pending.size();
      dir.held.erase(it);
      const auto skip = static_cast<std::size_t>(-static_cast<std::int64_t>(at));
      if (skip < pending.size()) deliver(std::span<const std::uint8_t>(pending).subspan(skip));
      progress = true;
      break;
    }
  }
}

void VrpnCapture::drain(Link& link, int side, const CapturedPacket& packet,
                        const Handler& handler) {
  Direction& dir = link.side[side];
  VrpnEvent event;
  event.packet = &packet;
  event.link = link.index;
  event.source = link.endpoint(side);
  event.destination = link.endpoint(1 - side);
  event.channel = vrpn::Channel::kTcp;
  vrpn::Decoded message;
  for (;;) {
    const auto status = dir.stream->next(message);
    if (status == vrpn::ReadStatus::kEnd) return;
    event.from_server = link.server_side == side;
    event.error = dir.stream->error();
    switch (status) {
      case vrpn::ReadStatus::kCookie:
        event.kind = VrpnEvent::Kind::kCookie;
        event.cookie = &dir.stream->cookie();
        break;
      case vrpn::ReadStatus::kMessage:
        if (message.kind == vrpn::MessageKind::kUdpDescription) {
          const auto& udp = std::get<vrpn::UdpDescription>(message.body);
          link.udp_receiver[side] = Endpoint{parse_ipv4(udp.host), udp.port};
        }
        if (link.server_side < 0 && (message.kind == vrpn::MessageKind::kPosQuat ||
                                     message.kind == vrpn::MessageKind::kVelocity ||
                                     message.kind == vrpn::MessageKind::kAcceleration)) {
          link.server_side = side;  // whoever reports is the tracker's server
          event.from_server = true;
        }
        event.kind = VrpnEvent::Kind::kMessage;
        event.message = &message;
        break;
      case vrpn::ReadStatus::kRejected:
        event.kind = VrpnEvent::Kind::kRejected;
        break;
      case vrpn::ReadStatus::kFatal:
      case vrpn::ReadStatus::kEnd:
        event.kind = VrpnEvent::Kind::kStreamFailed;
        dir.stopped = true;
        break;
    }
    handler(event);
    if (dir.stopped) return;
  }
}

void VrpnCapture::feed_udp(Link& link, int receiver, const CapturedPacket& packet,
                           const Handler& handler) {
  ++counters_.udp_datagrams;
  const int sender = 1 - receiver;  // its ids are those it described on its TCP direction
  VrpnEvent event;
  event.packet = &packet;
  event.link = link.index;
  event.source = packet.source;
  event.destination = packet.destination;
  event.channel = vrpn::Channel::kUdp;
  vrpn::DatagramReader reader(link.side[sender].decoder, packet.payload);
  vrpn::Decoded message;
  for (;;) {
    const auto status = reader.next(message);
    if (status == vrpn::ReadStatus::kEnd) return;
    if (status == vrpn::ReadStatus::kMessage && link.server_side < 0 &&
        message.kind != vrpn::MessageKind::kOther)
      link.server_side = sender;
    event.from_server = link.server_side == sender;
    event.kind = status == vrpn::ReadStatus::kMessage ? VrpnEvent::Kind::kMessage
                                                      : VrpnEvent::Kind::kRejected;
    event.message = status == vrpn::ReadStatus::kMessage ? &message : nullptr;
    event.error = reader.error();
    handler(event);
  }
}

void VrpnCapture::finish(const Handler& handler) {
  (void)handler;  // holes are counted, there is nothing left to decode behind them
  for (auto& link : links_) {
    for (auto& dir : link->side) {
      if (!dir.held.empty()) {
        ++counters_.tcp_gaps;
        dir.held.clear();
        dir.held_bytes = 0;
      }
    }
  }
}

VrpnCaptureCounters VrpnCapture::counters() const {
  VrpnCaptureCounters result = counters_;
  for (const auto& link : links_)
    for (const auto& dir : link->side) add(result.decoder, dir.decoder.counters());
  return result;
}

}  // namespace quadtrack::inspect
