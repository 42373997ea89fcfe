#include "quadtrack/config/ipv4_literal.hpp"

#include <arpa/inet.h>

namespace quadtrack::config {

bool is_ipv4_literal(const std::string& text) {
  in_addr address{};
  return ::inet_pton(AF_INET, text.c_str(), &address) == 1;
}

}  // namespace quadtrack::config
