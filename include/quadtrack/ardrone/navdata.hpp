// Navdata decoder (UDP 5554, docs/protocols/ardrone.md §5): header, option blocks walked by their
// size field (unknown tags skipped), the demo and time blocks, and the
// checksum block verified. Never throws, never allocates; every rejected
// packet gets a NavdataError that NavdataCounters can count.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "quadtrack/ardrone/navdata_state.hpp"

namespace quadtrack::ardrone {

inline constexpr std::uint32_t kNavdataMagic = 0x55667788;
inline constexpr std::uint32_t kNavdataMagicAlt = 0x55667789;  // node-ar-drone accepts it too
inline constexpr std::size_t kNavdataHeaderBytes = 16;
inline constexpr std::size_t kOptionHeaderBytes = 4;   // uint16 tag, uint16 size (size includes it)
inline constexpr std::size_t kChecksumBlockBytes = 8;  // tag 0xFFFF, size 8, uint32 sum
inline constexpr std::size_t kBootstrapPacketBytes = kNavdataHeaderBytes + kChecksumBlockBytes;
inline constexpr std::size_t kDemoBlockBytes = 148;
inline constexpr std::size_t kDemoMinBlockBytes = 44;   // through num_frames: what we decode
inline constexpr std::size_t kMaxNavdataBytes = 4096;   // ARDroneLib NAVDATA_MAX_SIZE
inline constexpr std::size_t kMaxRecordedOptions = 64;  // option ids remembered per packet

// Option block tags (docs/protocols/ardrone.md §5.4).
namespace option_tag {
inline constexpr std::uint16_t kDemo = 0;
inline constexpr std::uint16_t kTime = 1;
inline constexpr std::uint16_t kRawMeasures = 2;
inline constexpr std::uint16_t kPhysMeasures = 3;
inline constexpr std::uint16_t kGyrosOffsets = 4;
inline constexpr std::uint16_t kEulerAngles = 5;
inline constexpr std::uint16_t kReferences = 6;
inline constexpr std::uint16_t kTrims = 7;
inline constexpr std::uint16_t kRcReferences = 8;
inline constexpr std::uint16_t kPwm = 9;
inline constexpr std::uint16_t kAltitude = 10;
inline constexpr std::uint16_t kVisionRaw = 11;
inline constexpr std::uint16_t kVisionOf = 12;
inline constexpr std::uint16_t kVision = 13;
inline constexpr std::uint16_t kVisionPerf = 14;
inline constexpr std::uint16_t kTrackersSend = 15;
inline constexpr std::uint16_t kVisionDetect = 16;
inline constexpr std::uint16_t kWatchdog = 17;
inline constexpr std::uint16_t kAdcDataFrame = 18;
inline constexpr std::uint16_t kVideoStream = 19;
inline constexpr std::uint16_t kGames = 20;
inline constexpr std::uint16_t kPressureRaw = 21;
inline constexpr std::uint16_t kMagneto = 22;
inline constexpr std::uint16_t kWindSpeed = 23;
inline constexpr std::uint16_t kKalmanPressure = 24;
inline constexpr std::uint16_t kHdvideoStream = 25;
inline constexpr std::uint16_t kWifi = 26;
inline constexpr std::uint16_t kZimmu3000 = 27;
inline constexpr std::uint16_t kChecksum = 0xFFFF;
}  // namespace option_tag

// "demo", "time", ..., "zimmu_3000", "checksum"; "unknown" for other tags.
std::string_view option_name(std::uint16_t tag);

// The demo block (tag 0) as sent, plus SI accessors. Angles are milli-degrees,
// altitude mm, velocities mm/s in the body frame. The signs of theta/phi/vx/vy
// relative to PCMD are unverified on hardware (docs/protocols/ardrone.md §5.5); the fake drone
// uses: theta < 0 nose down (as PCMD pitch), phi > 0 right bank (as PCMD roll),
// psi > 0 clockwise seen from above, vx > 0 forward, vy > 0 right.
struct NavdataDemo {
  std::uint32_t ctrl_state = 0;   // major << 16 | minor
  std::uint32_t battery_pct = 0;  // 0..100
  float theta_mdeg = 0.0f;        // pitch
  float phi_mdeg = 0.0f;          // roll
  float psi_mdeg = 0.0f;          // yaw, about +-180000
  std::int32_t altitude_mm = 0;
  float vx_mm_s = 0.0f;
  float vy_mm_s = 0.0f;
  float vz_mm_s = 0.0f;
  std::uint32_t num_frames = 0;

  std::uint16_t major() const { return ctrl_major(ctrl_state); }
  std::uint16_t minor() const { return ctrl_minor(ctrl_state); }
  double theta_rad() const;
  double phi_rad() const;
  double psi_rad() const;
  double altitude_m() const { return 1e-3 * altitude_mm; }
  double vx_m_s() const { return 1e-3 * vx_mm_s; }
  double vy_m_s() const { return 1e-3 * vy_mm_s; }
  double vz_m_s() const { return 1e-3 * vz_mm_s; }
  friend bool operator==(const NavdataDemo&, const NavdataDemo&) = default;
};

enum class NavdataError : std::uint8_t {
  kOk,
  kTruncated,          // shorter than the header, or a block header cut off
  kOversized,          // longer than kMaxNavdataBytes
  kBadMagic,           // not 0x55667788 (or ...89)
  kOptionTooSmall,     // a block size < 4 (a zero size would loop forever)
  kOptionOverrun,      // a block size runs past the end of the packet (lying size)
  kMissingChecksum,    // the blocks end without a checksum block
  kBadChecksumSize,    // checksum block size != 8
  kBadChecksum,        // stored sum != byte sum of everything before the block
  kDataAfterChecksum,  // bytes after the checksum block (it must be last)
  kBadDemoSize,        // demo block shorter than kDemoMinBlockBytes
};
inline constexpr std::size_t kNavdataErrorCount = 11;

// "ok", "truncated", "oversized", "bad_magic", "option_too_small",
// "option_overrun", "missing_checksum", "bad_checksum_size", "bad_checksum",
// "data_after_checksum", "bad_demo_size".
std::string_view to_string(NavdataError error);

struct Navdata {
  std::uint32_t magic = 0;
  std::uint32_t state = 0;  // state_bits
  std::uint32_t sequence = 0;
  std::uint32_t vision_flag = 0;

  bool has_demo = false;
  NavdataDemo demo;
  bool has_time = false;
  std::uint32_t time_raw = 0;  // top 11 bits seconds, low 21 bits microseconds

  // Tags of all blocks in order, checksum included (the first kMaxRecordedOptions).
  std::array<std::uint16_t, kMaxRecordedOptions> option_tags{};
  std::size_t option_count = 0;  // all blocks seen, may exceed kMaxRecordedOptions
  std::size_t unknown_options = 0;

  bool has_checksum = false;
  std::uint32_t checksum_stored = 0;
  std::uint32_t checksum_computed = 0;
  bool checksum_ok = false;

  std::span<const std::uint16_t> tags() const {
    return {option_tags.data(),
            option_count < kMaxRecordedOptions ? option_count : kMaxRecordedOptions};
  }
  bool bootstrap() const { return state_bits::has(state, state_bits::kNavdataBootstrap); }
  double time_s() const;  // of the time block
};

// Decodes one packet into `out` (reset first). On an error, `out` keeps what
// was decoded before the failure: the header for every error after kBadMagic,
// and the blocks walked so far - quadtrack-inspect prints that much.
NavdataError decode_navdata(std::span<const std::uint8_t> packet, Navdata& out);

// The plain unsigned 32-bit sum of the bytes (docs/protocols/ardrone.md §5.7).
std::uint32_t navdata_checksum(std::span<const std::uint8_t> bytes);

// Counts decoded and rejected packets by reason.
struct NavdataCounters {
  std::uint64_t accepted = 0;
  std::array<std::uint64_t, kNavdataErrorCount> rejected{};  // indexed by NavdataError (kOk unused)

  void count(NavdataError error);
  std::uint64_t rejected_total() const;
  std::uint64_t rejected_for(NavdataError error) const {
    return rejected[static_cast<std::size_t>(error)];
  }
};

}  // namespace quadtrack::ardrone
