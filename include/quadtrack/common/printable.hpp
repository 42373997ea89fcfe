// Untrusted bytes (names from the network: VRPN sender names, ...) made safe
// for one log or terminal line: printable ASCII as is, anything else as \xNN,
// cut to a bound. So a peer can neither forge a log line (a newline), nor drive
// the terminal (ESC), nor flood the log with one long name.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace quadtrack {

// `text` in single quotes; input beyond `max_bytes` is cut and marked "...".
inline std::string printable_quoted(std::string_view text, std::size_t max_bytes = 128) {
  constexpr char kHex[] = "0123456789abcdef";
  const bool cut = text.size() > max_bytes;
  if (cut) text = text.substr(0, max_bytes);
  std::string out = "'";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x7f || c == '\\' || c == '\'') {
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xf];
    } else {
      out += c;
    }
  }
  out += '\'';
  if (cut) out += "...";
  return out;
}

}  // namespace quadtrack
