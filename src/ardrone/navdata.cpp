#include "quadtrack/ardrone/navdata.hpp"

#include <bit>
#include <numbers>

namespace quadtrack::ardrone {
namespace detail {
namespace {

// Little-endian reads at any alignment (the structures are packed).
std::uint16_t le16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] | p[1] << 8); }
std::uint32_t le32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}
float lef32(const std::uint8_t* p) { return std::bit_cast<float>(le32(p)); }

constexpr double kMdegToRad = std::numbers::pi / 180000.0;

void decode_demo(const std::uint8_t* block, NavdataDemo& demo) {
  demo.ctrl_state = le32(block + 4);
  demo.battery_pct = le32(block + 8);
  demo.theta_mdeg = lef32(block + 12);
  demo.phi_mdeg = lef32(block + 16);
  demo.psi_mdeg = lef32(block + 20);
  demo.altitude_mm = static_cast<std::int32_t>(le32(block + 24));
  demo.vx_mm_s = lef32(block + 28);
  demo.vy_mm_s = lef32(block + 32);
  demo.vz_mm_s = lef32(block + 36);
  demo.num_frames = le32(block + 40);
}

constexpr std::string_view kOptionNames[] = {
    "demo",           "time",          "raw_measures", "phys_measures",  "gyros_offsets",
    "euler_angles",   "references",    "trims",        "rc_references",  "pwm",
    "altitude",       "vision_raw",    "vision_of",    "vision",         "vision_perf",
    "trackers_send",  "vision_detect", "watchdog",     "adc_data_frame", "video_stream",
    "games",          "pressure_raw",  "magneto",      "wind_speed",     "kalman_pressure",
    "hdvideo_stream", "wifi",          "zimmu_3000"};
constexpr std::size_t kKnownDataTags = std::size(kOptionNames);

}  // namespace
}  // namespace detail

std::string_view option_name(std::uint16_t tag) {
  if (tag == option_tag::kChecksum) return "checksum";
  return tag < detail::kKnownDataTags ? detail::kOptionNames[tag] : std::string_view{"unknown"};
}

std::string_view to_string(NavdataError error) {
  switch (error) {
    case NavdataError::kOk:
      return "ok";
    case NavdataError::kTruncated:
      return "truncated";
    case NavdataError::kOversized:
      return "oversized";
    case NavdataError::kBadMagic:
      return "bad_magic";
    case NavdataError::kOptionTooSmall:
      return "option_too_small";
    case NavdataError::kOptionOverrun:
      return "option_overrun";
    case NavdataError::kMissingChecksum:
      return "missing_checksum";
    case NavdataError::kBadChecksumSize:
      return "bad_checksum_size";
    case NavdataError::kBadChecksum:
      return "bad_checksum";
    case NavdataError::kDataAfterChecksum:
      return "data_after_checksum";
    case NavdataError::kBadDemoSize:
      return "bad_demo_size";
  }
  return "unknown";
}

double NavdataDemo::theta_rad() const { return detail::kMdegToRad * theta_mdeg; }
double NavdataDemo::phi_rad() const { return detail::kMdegToRad * phi_mdeg; }
double NavdataDemo::psi_rad() const { return detail::kMdegToRad * psi_mdeg; }

double Navdata::time_s() const {
  return static_cast<double>(time_raw >> 21) + 1e-6 * static_cast<double>(time_raw & 0x1fffffu);
}

std::uint32_t navdata_checksum(std::span<const std::uint8_t> bytes) {
  std::uint32_t sum = 0;
  for (const std::uint8_t b : bytes) sum += b;
  return sum;
}

NavdataError decode_navdata(std::span<const std::uint8_t> packet, Navdata& out) {
  out = Navdata{};
  const std::size_t size = packet.size();
  if (size > kMaxNavdataBytes) return NavdataError::kOversized;
  if (size < kNavdataHeaderBytes) return NavdataError::kTruncated;
  const std::uint8_t* p = packet.data();
  out.magic = detail::le32(p);
  if (out.magic != kNavdataMagic && out.magic != kNavdataMagicAlt) return NavdataError::kBadMagic;
  out.state = detail::le32(p + 4);
  out.sequence = detail::le32(p + 8);
  out.vision_flag = detail::le32(p + 12);

  // Bounded: every block is at least 4 bytes, so at most size / 4 iterations.
  std::size_t offset = kNavdataHeaderBytes;
  for (;;) {
    if (offset == size) return NavdataError::kMissingChecksum;
    if (size - offset < kOptionHeaderBytes) return NavdataError::kTruncated;
    const std::uint16_t tag = detail::le16(p + offset);
    const std::size_t block = detail::le16(p + offset + 2);
    if (block < kOptionHeaderBytes) return NavdataError::kOptionTooSmall;
    if (block > size - offset) return NavdataError::kOptionOverrun;
    if (out.option_count < kMaxRecordedOptions) out.option_tags[out.option_count] = tag;
    ++out.option_count;

    if (tag == option_tag::kChecksum) {
      if (block != kChecksumBlockBytes) return NavdataError::kBadChecksumSize;
      out.has_checksum = true;
      out.checksum_stored = detail::le32(p + offset + 4);
      out.checksum_computed = navdata_checksum(packet.first(offset));
      out.checksum_ok = out.checksum_stored == out.checksum_computed;
      if (!out.checksum_ok) return NavdataError::kBadChecksum;
      if (offset + block != size) return NavdataError::kDataAfterChecksum;
      return NavdataError::kOk;
    }
    if (tag == option_tag::kDemo) {
      if (block < kDemoMinBlockBytes) return NavdataError::kBadDemoSize;
      detail::decode_demo(p + offset, out.demo);
      out.has_demo = true;
    } else if (tag == option_tag::kTime && block >= 8) {
      out.time_raw = detail::le32(p + offset + 4);
      out.has_time = true;
    } else if (tag >= detail::kKnownDataTags) {
      ++out.unknown_options;  // e.g. tags 28/29 of firmware 2.4.x: skipped by size
    }
    offset += block;
  }
}

void NavdataCounters::count(NavdataError error) {
  if (error == NavdataError::kOk) {
    ++accepted;
  } else {
    ++rejected[static_cast<std::size_t>(error)];
  }
}

std::uint64_t NavdataCounters::rejected_total() const {
  std::uint64_t total = 0;
  for (const std::uint64_t n : rejected) total += n;
  return total;
}

}  // namespace quadtrack::ardrone
