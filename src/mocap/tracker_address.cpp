#include "quadtrack/mocap/tracker_address.hpp"

#include <cctype>

namespace quadtrack::mocap {

namespace {

bool consume_prefix(std::string_view& text, std::string_view prefix) {
  if (text.substr(0, prefix.size()) != prefix) return false;
  text.remove_prefix(prefix.size());
  return true;
}

bool valid_host_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '.' || c == '-' || c == '_';
}

}  // namespace

const char* to_string(ConnectionMode mode) {
  return mode == ConnectionMode::kTcpOnly ? "tcp-only" : "call-back";
}

std::string TrackerAddress::to_string() const {
  std::string text = name + "@";
  if (mode == ConnectionMode::kTcpOnly) text += "tcp://";
  return text + host + ":" + std::to_string(port);
}

TrackerAddressResult parse_tracker_address(std::string_view text) {
  TrackerAddressResult result;
  const auto fail = [&](const std::string& why) {
    // Appended piecewise: g++ 12 warns falsely (-Wrestrict) on "'" + std::string.
    result.error.assign(1, '\'').append(text).append("': ").append(why);
    return result;
  };
  const std::size_t at = text.find('@');
  if (at == std::string_view::npos) return fail("expected name@host[:port]");
  const std::string_view name = text.substr(0, at);
  if (name.empty()) return fail("empty tracker name");
  if (name.size() > kVrpnMaxNameLength) return fail("tracker name longer than 99 bytes");
  std::string_view rest = text.substr(at + 1);

  TrackerAddress& address = result.address;
  address.name = std::string(name);
  if (consume_prefix(rest, "tcp://") || consume_prefix(rest, "tcp:")) {
    address.mode = ConnectionMode::kTcpOnly;
  } else if (consume_prefix(rest, "x-vrpn://") || consume_prefix(rest, "x-vrpn:")) {
    address.mode = ConnectionMode::kCallback;
  } else if (rest.find("://") != std::string_view::npos) {
    return fail("unsupported scheme (use host:port or tcp://host:port)");
  }

  const std::size_t colon = rest.find(':');
  const std::string_view host = rest.substr(0, colon);
  if (host.empty()) return fail("empty host");
  for (const char c : host) {
    if (!valid_host_char(c)) return fail("invalid character in host");
  }
  address.host = std::string(host);
  if (colon != std::string_view::npos) {
    const std::string_view port = rest.substr(colon + 1);
    if (port.empty() || port.size() > 5) return fail("port must be 1..65535");
    unsigned value = 0;
    for (const char c : port) {
      if (std::isdigit(static_cast<unsigned char>(c)) == 0) return fail("port must be 1..65535");
      value = value * 10 + static_cast<unsigned>(c - '0');
    }
    if (value == 0 || value > 65535) return fail("port must be 1..65535");
    address.port = static_cast<std::uint16_t>(value);
  }
  return result;
}

}  // namespace quadtrack::mocap
