#include "quadtrack/mocap/vrpn_system.hpp"

#include <algorithm>
#include <cstring>

#include "vrpn_bytes.hpp"

namespace quadtrack::mocap::vrpn {
namespace {

std::string_view as_text(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

// No control characters (names may be UTF-8, e.g. a Motive rigid-body name).
bool printable(std::string_view text) {
  return std::all_of(text.begin(), text.end(), [](char c) {
    const auto byte = static_cast<unsigned char>(c);
    return byte >= 0x20 && byte != 0x7f;
  });
}

// A NUL-terminated string that fills `bytes` exactly; false if not.
bool nul_terminated(std::span<const std::uint8_t> bytes, std::string_view& text) {
  if (bytes.empty() || bytes.back() != 0) return false;
  text = as_text(bytes.first(bytes.size() - 1));
  return text.find('\0') == std::string_view::npos;
}

void copy_text(std::uint8_t* p, std::string_view text) {
  std::memcpy(p, text.data(), text.size());
  p[text.size()] = 0;
}

}  // namespace

Error decode_name_description(const RawMessage& message, NameDescription& out) {
  const auto payload = message.payload;
  if (payload.size() < 4) return Error::kBadDescription;
  const std::int32_t declared = detail::read_i32(payload.data());
  // N counts the NUL; the name must fill the rest of the payload exactly.
  if (declared < 2 || static_cast<std::size_t>(declared) > kMaxNameSize ||
      static_cast<std::size_t>(declared) != payload.size() - 4)
    return Error::kBadDescription;
  std::string_view name;
  if (!nul_terminated(payload.subspan(4), name) || !printable(name)) return Error::kBadDescription;
  out.id = message.header.sender;
  out.name = name;
  return Error::kNone;
}

Error decode_udp_description(const RawMessage& message, UdpDescription& out) {
  const std::int32_t port = message.header.sender;
  if (port < 1 || port > 65535) return Error::kBadUdpDescription;
  std::string_view host;
  if (message.payload.size() > 64 || !nul_terminated(message.payload, host) || host.empty() ||
      !printable(host))
    return Error::kBadUdpDescription;
  out.port = static_cast<std::uint16_t>(port);
  out.host = host;
  return Error::kNone;
}

Error decode_log_description(const RawMessage& message, LogDescription& out) {
  const auto payload = message.payload;
  if (payload.size() < 8) return Error::kBadLogDescription;
  const std::int32_t in_length = detail::read_i32(payload.data());
  const std::int32_t out_length = detail::read_i32(payload.data() + 4);
  if (in_length < 0 || out_length < 0) return Error::kBadLogDescription;
  const std::size_t in_size = static_cast<std::size_t>(in_length);
  const std::size_t out_size = static_cast<std::size_t>(out_length);
  // in-file, NUL, out-file, NUL
  if (in_size > payload.size() || out_size > payload.size() ||
      payload.size() != 8 + in_size + 1 + out_size + 1)
    return Error::kBadLogDescription;
  std::string_view in_file, out_file;
  if (!nul_terminated(payload.subspan(8, in_size + 1), in_file) ||
      !nul_terminated(payload.subspan(8 + in_size + 1), out_file))
    return Error::kBadLogDescription;
  out.mode = message.header.sender;
  out.in_file = in_file;
  out.out_file = out_file;
  return Error::kNone;
}

bool write_name_description(MessageWriter& writer, std::int32_t type, const TimeValue& time,
                            std::uint32_t seqno, std::int32_t id, std::string_view name) {
  if (type != system_type::kSenderDescription && type != system_type::kTypeDescription)
    return false;
  if (name.empty() || name.size() + 1 > kMaxNameSize || name.find('\0') != std::string_view::npos)
    return false;
  const auto payload = writer.append_uninitialized({0, time, id, type, seqno}, 4 + name.size() + 1);
  if (payload.empty()) return false;
  detail::write_i32(payload.data(), static_cast<std::int32_t>(name.size() + 1));
  copy_text(payload.data() + 4, name);
  return true;
}

bool write_udp_description(MessageWriter& writer, const TimeValue& time, std::uint32_t seqno,
                           std::uint16_t port, std::string_view host) {
  if (port == 0 || host.empty() || host.size() >= 64 || host.find('\0') != std::string_view::npos)
    return false;
  const auto payload = writer.append_uninitialized(
      {0, time, static_cast<std::int32_t>(port), system_type::kUdpDescription, seqno},
      host.size() + 1);
  if (payload.empty()) return false;
  copy_text(payload.data(), host);
  return true;
}

bool write_log_description(MessageWriter& writer, const TimeValue& time, std::uint32_t seqno,
                           std::int32_t mode, std::string_view in_file, std::string_view out_file) {
  if (in_file.find('\0') != std::string_view::npos || out_file.find('\0') != std::string_view::npos)
    return false;
  const auto payload =
      writer.append_uninitialized({0, time, mode, system_type::kLogDescription, seqno},
                                  8 + in_file.size() + out_file.size() + 2);
  if (payload.empty()) return false;
  detail::write_i32(payload.data(), static_cast<std::int32_t>(in_file.size()));
  detail::write_i32(payload.data() + 4, static_cast<std::int32_t>(out_file.size()));
  copy_text(payload.data() + 8, in_file);
  copy_text(payload.data() + 8 + in_file.size() + 1, out_file);
  return true;
}

bool write_disconnect(MessageWriter& writer, const TimeValue& time, std::uint32_t seqno) {
  return writer.append({0, time, 0, system_type::kDisconnect, seqno}, {});
}

}  // namespace quadtrack::mocap::vrpn
