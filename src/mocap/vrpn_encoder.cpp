#include "quadtrack/mocap/vrpn_encoder.hpp"

#include "quadtrack/mocap/vrpn_system.hpp"

namespace quadtrack::mocap::vrpn {

LinkEncoder::LinkEncoder(std::int32_t max_ids) : senders_(max_ids), types_(max_ids) {}

std::optional<std::int32_t> LinkEncoder::add_sender(std::string_view name) {
  return senders_.add(name);
}

std::optional<std::int32_t> LinkEncoder::add_type(std::string_view name) {
  return types_.add(name);
}

bool LinkEncoder::write_sender_description(MessageWriter& writer, const TimeValue& time,
                                           std::int32_t id) {
  const auto name = senders_.name(id);
  if (!name || !write_name_description(writer, system_type::kSenderDescription, time,
                                       next_seqno(Channel::kTcp), id, *name))
    return false;
  take_seqno(Channel::kTcp);
  return true;
}

bool LinkEncoder::write_type_description(MessageWriter& writer, const TimeValue& time,
                                         std::int32_t id) {
  const auto name = types_.name(id);
  if (!name || !write_name_description(writer, system_type::kTypeDescription, time,
                                       next_seqno(Channel::kTcp), id, *name))
    return false;
  take_seqno(Channel::kTcp);
  return true;
}

bool LinkEncoder::write_descriptions(MessageWriter& writer, const TimeValue& time) {
  const std::size_t size_before = writer.size();
  const std::size_t count_before = writer.message_count();
  const auto seqno_before = seqno_;
  bool ok = true;
  for (std::int32_t id = 0; ok && id < senders_.end_id(); ++id)
    if (senders_.known(id)) ok = write_sender_description(writer, time, id);
  for (std::int32_t id = 0; ok && id < types_.end_id(); ++id)
    if (types_.known(id)) ok = write_type_description(writer, time, id);
  if (!ok) {  // all or nothing
    writer.truncate(size_before, count_before);
    seqno_ = seqno_before;
  }
  return ok;
}

bool LinkEncoder::write_udp_description(MessageWriter& writer, const TimeValue& time,
                                        std::uint16_t port, std::string_view host) {
  if (!vrpn::write_udp_description(writer, time, next_seqno(Channel::kTcp), port, host))
    return false;
  take_seqno(Channel::kTcp);
  return true;
}

bool LinkEncoder::write_pos_quat(MessageWriter& writer, Channel channel, const TimeValue& time,
                                 std::int32_t sender, std::int32_t type, const PosQuat& report) {
  const auto payload = writer.append_uninitialized({0, time, sender, type, next_seqno(channel)},
                                                   kPosQuatPayloadSize);
  if (payload.empty()) return false;
  encode_pos_quat(report, payload.first<kPosQuatPayloadSize>());
  take_seqno(channel);
  return true;
}

bool LinkEncoder::write_velocity(MessageWriter& writer, Channel channel, const TimeValue& time,
                                 std::int32_t sender, std::int32_t type, const Velocity& report) {
  const auto payload = writer.append_uninitialized({0, time, sender, type, next_seqno(channel)},
                                                   kVelocityPayloadSize);
  if (payload.empty()) return false;
  encode_velocity(report, payload.first<kVelocityPayloadSize>());
  take_seqno(channel);
  return true;
}

bool LinkEncoder::write_acceleration(MessageWriter& writer, Channel channel, const TimeValue& time,
                                     std::int32_t sender, std::int32_t type,
                                     const Acceleration& report) {
  const auto payload = writer.append_uninitialized({0, time, sender, type, next_seqno(channel)},
                                                   kAccelerationPayloadSize);
  if (payload.empty()) return false;
  encode_acceleration(report, payload.first<kAccelerationPayloadSize>());
  take_seqno(channel);
  return true;
}

bool LinkEncoder::write_user(MessageWriter& writer, Channel channel, const TimeValue& time,
                             std::int32_t sender, std::int32_t type,
                             std::span<const std::uint8_t> payload) {
  if (type < 0 || !writer.append({0, time, sender, type, next_seqno(channel)}, payload))
    return false;
  take_seqno(channel);
  return true;
}

}  // namespace quadtrack::mocap::vrpn
