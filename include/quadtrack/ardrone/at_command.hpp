// AT command vocabulary of the AR.Drone 2.0 (docs/protocols/ardrone.md §2-§3): command
// types, the REF / PCMD / CTRL constants, the PCMD argument structs and the
// float <-> int32 encoding of float arguments. Shared by the encoder and the parser.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace quadtrack::ardrone {

// The drone rejects a datagram longer than this as a whole (docs/protocols/ardrone.md §2).
inline constexpr std::size_t kMaxAtDatagramBytes = 1024;

enum class AtCommandType : std::uint8_t {
  kRef,        // AT*REF=seq,ctrl
  kPcmd,       // AT*PCMD=seq,flags,roll,pitch,gaz,yaw
  kPcmdMag,    // AT*PCMD_MAG=seq,flags,roll,pitch,gaz,yaw,psi,psi_accuracy
  kFtrim,      // AT*FTRIM=seq
  kCalib,      // AT*CALIB=seq,device
  kConfig,     // AT*CONFIG=seq,"key","value"
  kConfigIds,  // AT*CONFIG_IDS=seq,"session","profile","application"
  kComwdg,     // AT*COMWDG=seq
  kCtrl,       // AT*CTRL=seq,mode,0
  kOther,      // a well-formed command we do not interpret (LED, ANIM, PMODE, MISC, ...)
};

// "REF", "PCMD", ... ("OTHER" for kOther).
std::string_view to_string(AtCommandType type);

// AT*REF control bits (docs/protocols/ardrone.md §3.1). The take-off bit is a level (hold it while
// airborne); the emergency bit toggles emergency on its 0->1 edge.
namespace ref_bits {
inline constexpr std::uint32_t kEmergency = 1u << 8;  // "select": toggle emergency
inline constexpr std::uint32_t kTakeoff = 1u << 9;    // "start": take off / stay flying
// Bits 18, 20, 22, 24, 28 that the guide says must always be 1 (0x11540000).
inline constexpr std::uint32_t kLegacyBase =
    (1u << 18) | (1u << 20) | (1u << 22) | (1u << 24) | (1u << 28);
inline constexpr std::uint32_t kLand = kLegacyBase;                         // 290717696
inline constexpr std::uint32_t kFly = kLegacyBase | kTakeoff;               // 290718208
inline constexpr std::uint32_t kEmergencyPulse = kLegacyBase | kEmergency;  // 290717952
static_assert(kLand == 290717696u && kFly == 290718208u && kEmergencyPulse == 290717952u);

// The REF word a client sends: legacy bits plus take-off and emergency as asked.
constexpr std::uint32_t make(bool takeoff, bool emergency) {
  return kLegacyBase | (takeoff ? kTakeoff : 0u) | (emergency ? kEmergency : 0u);
}
}  // namespace ref_bits

// AT*PCMD flag bits (docs/protocols/ardrone.md §3.2). flags == 0 means hover (position hold): the
// four values are ignored by the drone.
namespace pcmd_flags {
inline constexpr std::uint32_t kProgressive = 1u << 0;  // use roll/pitch/gaz/yaw
inline constexpr std::uint32_t kCombinedYaw = 1u << 1;  // roll and yaw coupled
inline constexpr std::uint32_t kAbsolute = 1u << 2;     // PCMD_MAG: controller-relative
}  // namespace pcmd_flags

// AT*CTRL modes (docs/protocols/ardrone.md §3.9).
enum class CtrlMode : std::int32_t {
  kNoControl = 0,
  kConfigGet = 4,        // config text on TCP 5559
  kAck = 5,              // clears navdata state bit 6 (the CONFIG ACK)
  kCustomConfigGet = 6,  // lists the multi-config ids
};

// The four PCMD values are fractions in [-1, 1] of the configured limits.
// Drone conventions (docs/protocols/ardrone.md §3.2):
//   roll  > 0: bank right, move right        (scaled by control:euler_angle_max)
//   pitch < 0: nose down, move FORWARD       (scaled by control:euler_angle_max)
//   gaz   > 0: climb                         (scaled by control:control_vz_max)
//   yaw   > 0: spin right = clockwise from above (scaled by control:control_yaw)
// Use pcmd_from_control() (pcmd_mapping.hpp) to build one from the controller's u.
struct Pcmd {
  std::uint32_t flags = 0;  // pcmd_flags; 0 = hover
  float roll = 0.0f;
  float pitch = 0.0f;
  float gaz = 0.0f;
  float yaw = 0.0f;

  static constexpr Pcmd hover() { return Pcmd{}; }
  bool is_hover() const { return (flags & pcmd_flags::kProgressive) == 0; }
  friend bool operator==(const Pcmd&, const Pcmd&) = default;
};

// PCMD plus the controlling device's heading and its accuracy, both in [-1, 1].
struct PcmdMag {
  Pcmd pcmd;
  float psi = 0.0f;
  float psi_accuracy = 0.0f;
  friend bool operator==(const PcmdMag&, const PcmdMag&) = default;
};

// Float arguments travel as the decimal value of their IEEE-754 bits read as a
// signed int32 (docs/protocols/ardrone.md §2.2): 0.3f -> 1050253722, -0.0f -> -2147483648.
constexpr std::int32_t float_to_at_int(float value) { return std::bit_cast<std::int32_t>(value); }
constexpr float at_int_to_float(std::int32_t bits) { return std::bit_cast<float>(bits); }

}  // namespace quadtrack::ardrone
