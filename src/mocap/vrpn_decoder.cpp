#include "quadtrack/mocap/vrpn_decoder.hpp"

#include <algorithm>

namespace quadtrack::mocap::vrpn {

std::string_view to_string(MessageKind kind) {
  switch (kind) {
    case MessageKind::kSenderDescription:
      return "sender_description";
    case MessageKind::kTypeDescription:
      return "type_description";
    case MessageKind::kUdpDescription:
      return "udp_description";
    case MessageKind::kLogDescription:
      return "log_description";
    case MessageKind::kDisconnect:
      return "disconnect";
    case MessageKind::kPosQuat:
      return "pos_quat";
    case MessageKind::kVelocity:
      return "velocity";
    case MessageKind::kAcceleration:
      return "acceleration";
    case MessageKind::kPing:
      return "ping";
    case MessageKind::kPong:
      return "pong";
    case MessageKind::kOther:
      return "other";
    case MessageKind::kCount:
      break;
  }
  return "unknown";
}

LinkDecoder::LinkDecoder(const DecoderSettings& settings)
    : settings_(settings), senders_(settings.max_ids), types_(settings.max_ids) {}

void LinkDecoder::reset() {
  senders_.clear();
  types_.clear();
  peer_udp_ = {};
  udp_sequence_started_ = false;
  udp_expected_seqno_ = 0;
  other_run_ = 0;
}

bool LinkDecoder::track_udp_sequence(std::uint32_t seqno) {
  if (!udp_sequence_started_) {
    udp_sequence_started_ = true;
  } else {
    // Signed distance, so that a late datagram is not read as a huge gap.
    const auto ahead = static_cast<std::int32_t>(seqno - udp_expected_seqno_);
    if (ahead < 0 || ahead > kMaxSeqnoJump) {
      // Late, or far ahead: not this numbering. Dropped, unless it is a new
      // numbering (a restarted peer) that stands on its own: a run of it in
      // kResyncAfterLate datagrams with none of the old numbering between.
      // Counting datagrams, not messages: one forged datagram of many
      // messages is not a run, and the true stream ends any run it meets.
      ++(ahead < 0 ? counters_.udp_out_of_order : counters_.udp_jumps);
      if (counters_.datagrams != other_run_datagram_) {
        other_run_datagram_ = counters_.datagrams;
        ++other_run_;
      }
      if (other_run_ < kResyncAfterLate) return true;
      ++counters_.udp_resyncs;  // follow the new numbering from here; no loss is counted
    } else {
      counters_.udp_lost += static_cast<std::uint64_t>(ahead);  // at most kMaxSeqnoJump
    }
  }
  other_run_ = 0;
  udp_expected_seqno_ = seqno + 1;
  return false;
}

Error LinkDecoder::decode(const RawMessage& message, Channel channel, Decoded& out) {
  out.late = channel == Channel::kUdp && track_udp_sequence(message.header.seqno);
  out.channel = channel;
  out.header = message.header;
  out.payload = message.payload;
  out.sender = {};
  out.type = {};
  out.body = std::monostate{};
  const Error error =
      message.header.type < 0 ? decode_system(message, out) : decode_user(message, out);
  if (error != Error::kNone) {
    counters_.rejected.add(error);
    return error;
  }
  ++counters_.messages;
  ++counters_.by_kind[static_cast<std::size_t>(out.kind)];
  ++(channel == Channel::kUdp ? counters_.udp_messages : counters_.tcp_messages);
  return Error::kNone;
}

Error LinkDecoder::decode_system(const RawMessage& message, Decoded& out) {
  switch (message.header.type) {
    case system_type::kSenderDescription:
    case system_type::kTypeDescription: {
      const bool is_sender = message.header.type == system_type::kSenderDescription;
      NameDescription description;
      if (const Error e = decode_name_description(message, description); e != Error::kNone)
        return e;
      NameTable& table = is_sender ? senders_ : types_;
      const auto previous = table.name(description.id);
      const bool renamed = previous && *previous != description.name;
      if (const Error e = table.set(description.id, description.name); e != Error::kNone) return e;
      if (renamed) ++counters_.redescriptions;
      out.kind = is_sender ? MessageKind::kSenderDescription : MessageKind::kTypeDescription;
      out.body = description;
      return Error::kNone;
    }
    case system_type::kUdpDescription: {
      UdpDescription description;
      if (const Error e = decode_udp_description(message, description); e != Error::kNone) return e;
      // Keep our own copy: the payload's bytes do not outlive this call.
      const std::size_t n = std::min(description.host.size(), peer_udp_host_.size());
      std::copy_n(description.host.begin(), n, peer_udp_host_.begin());
      peer_udp_ = {description.port, std::string_view(peer_udp_host_.data(), n)};
      out.kind = MessageKind::kUdpDescription;
      out.body = description;
      return Error::kNone;
    }
    case system_type::kLogDescription: {
      LogDescription description;
      if (const Error e = decode_log_description(message, description); e != Error::kNone) return e;
      out.kind = MessageKind::kLogDescription;
      out.body = description;
      return Error::kNone;
    }
    case system_type::kDisconnect:
      out.kind = MessageKind::kDisconnect;
      return Error::kNone;
    default:
      return Error::kUnknownSystemType;
  }
}

Error LinkDecoder::decode_user(const RawMessage& message, Decoded& out) {
  const auto type_name = types_.name(message.header.type);
  if (!type_name) return Error::kUndescribedType;
  const auto sender_name = senders_.name(message.header.sender);
  if (!sender_name) return Error::kUndescribedSender;
  switch (types_.kind(message.header.type)) {
    case TypeKind::kPosQuat: {
      PosQuat report;
      if (const Error e = decode_pos_quat(message.payload, report); e != Error::kNone) return e;
      out.kind = MessageKind::kPosQuat;
      out.body = report;
      break;
    }
    case TypeKind::kVelocity: {
      Velocity report;
      if (const Error e = decode_velocity(message.payload, report); e != Error::kNone) return e;
      out.kind = MessageKind::kVelocity;
      out.body = report;
      break;
    }
    case TypeKind::kAcceleration: {
      Acceleration report;
      if (const Error e = decode_acceleration(message.payload, report); e != Error::kNone) return e;
      out.kind = MessageKind::kAcceleration;
      out.body = report;
      break;
    }
    case TypeKind::kPing:
      out.kind = MessageKind::kPing;
      break;
    case TypeKind::kPong:
      out.kind = MessageKind::kPong;
      break;
    case TypeKind::kOther:
      out.kind = MessageKind::kOther;
      break;
  }
  out.sender = *sender_name;
  out.type = *type_name;
  return Error::kNone;
}

DatagramReader::DatagramReader(LinkDecoder& decoder, std::span<const std::uint8_t> datagram)
    : decoder_(decoder), rest_(datagram) {
  decoder_.count_datagram();
  if (datagram.empty()) {  // not even a header
    error_ = Error::kTruncatedHeader;
    pending_empty_ = true;
  }
}

ReadStatus DatagramReader::next(Decoded& out) {
  if (pending_empty_) {
    pending_empty_ = false;
    decoder_.count_rejected(error_);
    return ReadStatus::kRejected;
  }
  if (rest_.empty()) return ReadStatus::kEnd;
  const FrameResult framed = frame_datagram_message(rest_, decoder_.settings().max_message_length);
  if (framed.status != FrameStatus::kMessage) {
    // The rest cannot be framed: a lying length hides where the next message starts.
    error_ = framed.error == Error::kNone ? Error::kTruncatedMessage : framed.error;
    rest_ = {};
    decoder_.count_rejected(error_);
    return ReadStatus::kRejected;
  }
  rest_ = rest_.subspan(framed.message.wire_size);
  error_ = decoder_.decode(framed.message, Channel::kUdp, out);
  return error_ == Error::kNone ? ReadStatus::kMessage : ReadStatus::kRejected;
}

}  // namespace quadtrack::mocap::vrpn
