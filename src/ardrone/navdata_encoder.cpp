#include "quadtrack/ardrone/navdata_encoder.hpp"

#include <bit>

namespace quadtrack::ardrone {
namespace detail {
namespace {

constexpr std::uint16_t kFullModeBlockBytes[] = {148, 8,  52, 46, 16,  12,  88,  16, 24, 76,
                                                 56,  16, 44, 92, 108, 364, 328, 8,  40, 65,
                                                 12,  18, 75, 56, 72,  32,  8,   216};
static_assert(std::size(kFullModeBlockBytes) == 28);

void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::uint8_t* p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
void putf32(std::uint8_t* p, float v) { put32(p, std::bit_cast<std::uint32_t>(v)); }

constexpr std::uint32_t kDetectCameraTypeNone = 3;  // as in the real fixture

}  // namespace
}  // namespace detail

std::uint16_t full_mode_block_bytes(std::uint16_t tag) {
  return tag < std::size(detail::kFullModeBlockBytes) ? detail::kFullModeBlockBytes[tag] : 0;
}

void NavdataWriter::begin(std::uint32_t state, std::uint32_t sequence, std::uint32_t vision_flag) {
  detail::put32(buffer_.data(), kNavdataMagic);
  detail::put32(buffer_.data() + 4, state);
  detail::put32(buffer_.data() + 8, sequence);
  detail::put32(buffer_.data() + 12, vision_flag);
  size_ = kNavdataHeaderBytes;
}

bool NavdataWriter::add_zero_block(std::uint16_t tag, std::size_t block_bytes) {
  // Keep room for the checksum block; a block size must fit its uint16 field.
  if (block_bytes < kOptionHeaderBytes || block_bytes > 0xffff ||
      block_bytes > kCapacity - kChecksumBlockBytes - size_) {
    return false;
  }
  std::uint8_t* p = buffer_.data() + size_;
  detail::put16(p, tag);
  detail::put16(p + 2, static_cast<std::uint16_t>(block_bytes));
  for (std::size_t i = kOptionHeaderBytes; i < block_bytes; ++i) p[i] = 0;
  size_ += block_bytes;
  return true;
}

bool NavdataWriter::add_block(std::uint16_t tag, std::span<const std::uint8_t> payload) {
  const std::size_t start = size_;
  if (payload.size() > 0xffff || !add_zero_block(tag, kOptionHeaderBytes + payload.size())) {
    return false;
  }
  for (std::size_t i = 0; i < payload.size(); ++i) {
    buffer_[start + kOptionHeaderBytes + i] = payload[i];
  }
  return true;
}

bool NavdataWriter::add_demo(const NavdataDemo& demo) {
  const std::size_t start = size_;
  if (!add_zero_block(option_tag::kDemo, kDemoBlockBytes)) return false;
  std::uint8_t* p = buffer_.data() + start;
  detail::put32(p + 4, demo.ctrl_state);
  detail::put32(p + 8, demo.battery_pct);
  detail::putf32(p + 12, demo.theta_mdeg);
  detail::putf32(p + 16, demo.phi_mdeg);
  detail::putf32(p + 20, demo.psi_mdeg);
  detail::put32(p + 24, static_cast<std::uint32_t>(demo.altitude_mm));
  detail::putf32(p + 28, demo.vx_mm_s);
  detail::putf32(p + 32, demo.vy_mm_s);
  detail::putf32(p + 36, demo.vz_mm_s);
  detail::put32(p + 40, demo.num_frames);
  detail::put32(p + 96, detail::kDetectCameraTypeNone);
  return true;
}

bool NavdataWriter::add_time(std::uint32_t time_raw) {
  const std::size_t start = size_;
  if (!add_zero_block(option_tag::kTime, 8)) return false;
  detail::put32(buffer_.data() + start + 4, time_raw);
  return true;
}

std::span<const std::uint8_t> NavdataWriter::finish() {
  // add_* always leave room for these 8 bytes.
  const std::uint32_t sum = navdata_checksum(bytes());
  std::uint8_t* p = buffer_.data() + size_;
  detail::put16(p, option_tag::kChecksum);
  detail::put16(p + 2, static_cast<std::uint16_t>(kChecksumBlockBytes));
  detail::put32(p + 4, sum);
  size_ += kChecksumBlockBytes;
  return bytes();
}

std::span<const std::uint8_t> NavdataWriter::bootstrap(std::uint32_t state, std::uint32_t sequence,
                                                       std::uint32_t vision_flag) {
  begin(state, sequence, vision_flag);
  return finish();
}

std::span<const std::uint8_t> NavdataWriter::demo_packet(std::uint32_t state,
                                                         std::uint32_t sequence,
                                                         const NavdataDemo& demo) {
  begin(state, sequence);
  add_demo(demo);
  add_zero_block(option_tag::kVisionDetect, full_mode_block_bytes(option_tag::kVisionDetect));
  return finish();
}

std::span<const std::uint8_t> NavdataWriter::full_packet(std::uint32_t state,
                                                         std::uint32_t sequence,
                                                         const NavdataDemo& demo,
                                                         std::uint32_t time_raw) {
  begin(state, sequence);
  add_demo(demo);
  add_time(time_raw);
  for (std::uint16_t tag = 2; tag < std::size(detail::kFullModeBlockBytes); ++tag) {
    add_zero_block(tag, full_mode_block_bytes(tag));
  }
  return finish();
}

}  // namespace quadtrack::ardrone
