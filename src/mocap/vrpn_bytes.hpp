// Big-endian reads and writes for the VRPN codec (internal).
#pragma once

#include <bit>
#include <cstdint>

namespace quadtrack::mocap::vrpn::detail {

inline std::uint32_t read_u32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 |
         std::uint32_t{p[3]};
}
inline std::int32_t read_i32(const std::uint8_t* p) {
  return static_cast<std::int32_t>(read_u32(p));
}
inline double read_f64(const std::uint8_t* p) {
  const std::uint64_t bits = std::uint64_t{read_u32(p)} << 32 | read_u32(p + 4);
  return std::bit_cast<double>(bits);
}

inline void write_u32(std::uint8_t* p, std::uint32_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 24);
  p[1] = static_cast<std::uint8_t>(v >> 16);
  p[2] = static_cast<std::uint8_t>(v >> 8);
  p[3] = static_cast<std::uint8_t>(v);
}
inline void write_i32(std::uint8_t* p, std::int32_t v) {
  write_u32(p, static_cast<std::uint32_t>(v));
}
inline void write_f64(std::uint8_t* p, double v) {
  const auto bits = std::bit_cast<std::uint64_t>(v);
  write_u32(p, static_cast<std::uint32_t>(bits >> 32));
  write_u32(p + 4, static_cast<std::uint32_t>(bits));
}

}  // namespace quadtrack::mocap::vrpn::detail
