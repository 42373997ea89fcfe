// Navdata encoder, for the fake drone and tests: builds bootstrap, demo and
// full-mode packets that decode_navdata() (and node-ar-drone) accept, always
// ending in the checksum block. Fixed buffer, no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "quadtrack/ardrone/navdata.hpp"

namespace quadtrack::ardrone {

// Block size (header included) each tag has in a real full-mode packet
// (node-ar-drone's fixture, docs/protocols/ardrone.md §5.4); 0 for tags not in that table.
std::uint16_t full_mode_block_bytes(std::uint16_t tag);
// 16 + the 28 data blocks (tags 0..27) + 8 = 2120 bytes, as the fixture.
inline constexpr std::size_t kFullModePacketBytes = 2120;
// 16 + demo 148 + vision_detect 328 + 8 (the default navdata_options).
inline constexpr std::size_t kDemoPacketBytes = 500;

class NavdataWriter {
 public:
  static constexpr std::size_t kCapacity = kMaxNavdataBytes;

  // Starts a packet: magic, state, sequence, vision flag.
  void begin(std::uint32_t state, std::uint32_t sequence, std::uint32_t vision_flag = 1);
  // Each add returns false (and adds nothing) if the block would not leave
  // room for the checksum block.
  bool add_demo(const NavdataDemo& demo);  // 148-byte demo block, deprecated fields zero
  bool add_time(std::uint32_t time_raw);   // 8-byte time block
  // A raw block: tag, size = 4 + payload.size(), payload.
  bool add_block(std::uint16_t tag, std::span<const std::uint8_t> payload);
  // A block of `block_bytes` (>= 4, header included) with a zero payload.
  bool add_zero_block(std::uint16_t tag, std::size_t block_bytes);
  // Appends the checksum block; the packet stays valid until the next begin().
  std::span<const std::uint8_t> finish();

  // Whole packets:
  // header + checksum (24 bytes); `state` should have state_bits::kNavdataBootstrap.
  std::span<const std::uint8_t> bootstrap(std::uint32_t state, std::uint32_t sequence,
                                          std::uint32_t vision_flag = 1);
  // header + demo + vision_detect (zeros) + checksum: 500 bytes.
  std::span<const std::uint8_t> demo_packet(std::uint32_t state, std::uint32_t sequence,
                                            const NavdataDemo& demo);
  // header + demo + time + tags 2..27 (zeros, fixture sizes) + checksum: 2120 bytes.
  std::span<const std::uint8_t> full_packet(std::uint32_t state, std::uint32_t sequence,
                                            const NavdataDemo& demo, std::uint32_t time_raw);

  std::span<const std::uint8_t> bytes() const { return {buffer_.data(), size_}; }

 private:
  std::array<std::uint8_t, kCapacity> buffer_{};
  std::size_t size_ = 0;
};

// Packs seconds and microseconds into the time block's word (11 + 21 bits).
constexpr std::uint32_t make_navdata_time(std::uint32_t seconds, std::uint32_t microseconds) {
  return (seconds << 21) | (microseconds & 0x1fffffu);
}

}  // namespace quadtrack::ardrone
