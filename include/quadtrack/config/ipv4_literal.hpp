// Whether a string is a dotted-quad IPv4 literal ("127.0.0.1"), as the
// settings that name an address require: links never resolve names (and so
// never reach an address nobody wrote down). Pure: no Asio, so that settings
// of the pure libraries validate addresses too.
#pragma once

#include <string>

namespace quadtrack::config {

// The same test as asio::ip::make_address_v4 (both are inet_pton(AF_INET)).
bool is_ipv4_literal(const std::string& text);

}  // namespace quadtrack::config
