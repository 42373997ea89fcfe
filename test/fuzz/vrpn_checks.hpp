// Invariants of the VRPN decoder shared by the vrpn-datagram and vrpn-stream
// fuzz targets: an accepted message is consistent with its header, its kind
// and the decoder's name tables, and re-encodes to the same bytes; the
// decoder's counters add up.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <variant>

#include "fuzz_check.hpp"
#include "quadtrack/mocap/vrpn_decoder.hpp"
#include "quadtrack/mocap/vrpn_tracker.hpp"

namespace quadtrack::fuzz {

namespace vrpn = mocap::vrpn;

template <std::size_t N>
bool all_finite(const std::array<double, N>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
}

// Tracker reports: encode(decoded) decodes to the same report.
inline void check_tracker_round_trip(const vrpn::Decoded& m) {
  if (const auto* p = std::get_if<vrpn::PosQuat>(&m.body)) {
    FUZZ_CHECK(m.kind == vrpn::MessageKind::kPosQuat && all_finite(p->pos) && all_finite(p->quat));
    std::array<std::uint8_t, vrpn::kPosQuatPayloadSize> bytes{};
    vrpn::encode_pos_quat(*p, bytes);
    vrpn::PosQuat again;
    FUZZ_CHECK(vrpn::decode_pos_quat(bytes, again) == vrpn::Error::kNone && again == *p);
  } else if (const auto* v = std::get_if<vrpn::Velocity>(&m.body)) {
    FUZZ_CHECK(m.kind == vrpn::MessageKind::kVelocity && all_finite(v->vel) &&
               all_finite(v->quat) && std::isfinite(v->dt));
    std::array<std::uint8_t, vrpn::kVelocityPayloadSize> bytes{};
    vrpn::encode_velocity(*v, bytes);
    vrpn::Velocity again;
    FUZZ_CHECK(vrpn::decode_velocity(bytes, again) == vrpn::Error::kNone && again == *v);
  } else if (const auto* a = std::get_if<vrpn::Acceleration>(&m.body)) {
    FUZZ_CHECK(m.kind == vrpn::MessageKind::kAcceleration && all_finite(a->acc) &&
               all_finite(a->quat) && std::isfinite(a->dt));
    std::array<std::uint8_t, vrpn::kAccelerationPayloadSize> bytes{};
    vrpn::encode_acceleration(*a, bytes);
    vrpn::Acceleration again;
    FUZZ_CHECK(vrpn::decode_acceleration(bytes, again) == vrpn::Error::kNone && again == *a);
  }
}

// The message written again (header, payload, padding) frames to the same header and payload.
inline void check_frame_round_trip(const vrpn::Decoded& m) {
  static std::array<std::uint8_t, vrpn::kMaxMessageLength + 8> buffer;
  vrpn::MessageWriter writer(buffer);
  FUZZ_CHECK(writer.append(m.header, m.payload));
  FUZZ_CHECK(writer.size() == vrpn::wire_size(m.header.length));
  const vrpn::FrameResult framed = vrpn::frame_message(writer.data());
  FUZZ_CHECK(framed.status == vrpn::FrameStatus::kMessage && framed.message.header == m.header);
  FUZZ_CHECK(std::equal(framed.message.payload.begin(), framed.message.payload.end(),
                        m.payload.begin(), m.payload.end()));
}

// An accepted message, checked right after the decoder returned it.
inline void check_accepted(const vrpn::LinkDecoder& decoder, const vrpn::Decoded& m,
                           vrpn::Channel channel) {
  FUZZ_CHECK(static_cast<std::size_t>(m.kind) < vrpn::kMessageKindCount);
  FUZZ_CHECK(m.channel == channel);
  FUZZ_CHECK(m.header.length >= vrpn::kHeaderSize &&
             m.header.length <= decoder.settings().max_message_length);
  FUZZ_CHECK(m.payload.size() == m.header.length - vrpn::kHeaderSize);
  FUZZ_CHECK(!m.late || channel == vrpn::Channel::kUdp);
  if (m.header.type >= 0) {
    // A user message: resolved through the peer's tables.
    FUZZ_CHECK(!m.type.empty() && !m.sender.empty());
    FUZZ_CHECK(decoder.types().name(m.header.type) == m.type);
    FUZZ_CHECK(decoder.senders().name(m.header.sender) == m.sender);
  } else if (const auto* d = std::get_if<vrpn::NameDescription>(&m.body)) {
    const bool sender = m.kind == vrpn::MessageKind::kSenderDescription;
    FUZZ_CHECK(sender || m.kind == vrpn::MessageKind::kTypeDescription);
    FUZZ_CHECK(!d->name.empty() && d->name.size() < vrpn::kMaxNameSize);
    FUZZ_CHECK((sender ? decoder.senders() : decoder.types()).name(d->id) == d->name);
  } else if (const auto* u = std::get_if<vrpn::UdpDescription>(&m.body)) {
    FUZZ_CHECK(m.kind == vrpn::MessageKind::kUdpDescription && u->port != 0);
    FUZZ_CHECK(decoder.peer_udp().port == u->port);
  }
  check_tracker_round_trip(m);
  check_frame_round_trip(m);
}

// The decoder's counters add up (all of them since construction).
inline void check_counters(const vrpn::Counters& c) {
  std::uint64_t kinds = 0;
  for (const auto n : c.by_kind) kinds += n;
  FUZZ_CHECK(kinds == c.messages);
  FUZZ_CHECK(c.tcp_messages + c.udp_messages == c.messages);
  FUZZ_CHECK(c.udp_resyncs <= c.udp_out_of_order + c.udp_jumps);
  // A forged seqno cannot make udp_lost absurd: each framed UDP message adds
  // at most kMaxSeqnoJump (issue 25: one made it 2,157,961,719).
  FUZZ_CHECK(c.udp_lost <= static_cast<std::uint64_t>(vrpn::LinkDecoder::kMaxSeqnoJump) *
                               (c.udp_messages + c.rejected.total()));
}

}  // namespace quadtrack::fuzz
