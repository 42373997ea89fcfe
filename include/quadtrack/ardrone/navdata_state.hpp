// The navdata 32-bit drone state word (docs/protocols/ardrone.md §5.6) and the demo block's
// ctrl_state (docs/protocols/ardrone.md §5.5), with names for logs and quadtrack-inspect.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace quadtrack::ardrone {

// Masks of the state word, bit 0 = least significant (ARDroneLib config.h).
namespace state_bits {
inline constexpr std::uint32_t kFlying = 1u << 0;           // airborne
inline constexpr std::uint32_t kVideo = 1u << 1;            // video enabled
inline constexpr std::uint32_t kVision = 1u << 2;           // vision enabled
inline constexpr std::uint32_t kControlAlgo = 1u << 3;      // 0 Euler-angle, 1 angular-rate control
inline constexpr std::uint32_t kAltitudeControl = 1u << 4;  // altitude control active
inline constexpr std::uint32_t kUserFeedbackStart = 1u << 5;  // start button state
inline constexpr std::uint32_t kCommandAck = 1u << 6;         // CONFIG processed; cleared by CTRL 5
inline constexpr std::uint32_t kCamera = 1u << 7;             // camera ready
inline constexpr std::uint32_t kTravelling = 1u << 8;         // travelling mode
inline constexpr std::uint32_t kUsb = 1u << 9;                // USB key ready
inline constexpr std::uint32_t kNavdataDemo = 1u << 10;       // demo data only
inline constexpr std::uint32_t kNavdataBootstrap = 1u << 11;  // no options yet: send navdata_demo
inline constexpr std::uint32_t kMotors = 1u << 12;            // motor problem
inline constexpr std::uint32_t kComLost = 1u << 13;           // communication lost
inline constexpr std::uint32_t kSoftwareFault = 1u << 14;     // land as soon as possible
inline constexpr std::uint32_t kVbatLow = 1u << 15;           // battery too low to fly
inline constexpr std::uint32_t kUserEmergency = 1u << 16;     // user emergency landing
inline constexpr std::uint32_t kTimerElapsed = 1u << 17;
inline constexpr std::uint32_t kMagnetoNeedsCalib = 1u << 18;  // send CALIB 0 in flight
inline constexpr std::uint32_t kAnglesOutOfRange = 1u << 19;
inline constexpr std::uint32_t kWind = 1u << 20;        // too much wind
inline constexpr std::uint32_t kUltrasound = 1u << 21;  // ultrasound sensor deaf
inline constexpr std::uint32_t kCutout = 1u << 22;      // cut-out system detected
inline constexpr std::uint32_t kPicVersion = 1u << 23;  // PIC version OK
inline constexpr std::uint32_t kAtcodecThread = 1u << 24;
inline constexpr std::uint32_t kNavdataThread = 1u << 25;
inline constexpr std::uint32_t kVideoThread = 1u << 26;
inline constexpr std::uint32_t kAcqThread = 1u << 27;
inline constexpr std::uint32_t kCtrlWatchdog = 1u << 28;  // control loop late (> 5 ms)
inline constexpr std::uint32_t kAdcWatchdog = 1u << 29;   // sensor board link late
inline constexpr std::uint32_t kComWatchdog = 1u << 30;   // no traffic: send COMWDG
inline constexpr std::uint32_t kEmergency = 1u << 31;     // motors off; clear with REF bit 8

// Bits that forbid a take-off (docs/protocols/ardrone.md §7 step 7): motors, battery, angles,
// ultrasound, cut-out, emergency.
inline constexpr std::uint32_t kPreflightFaults =
    kMotors | kVbatLow | kAnglesOutOfRange | kUltrasound | kCutout | kEmergency;

constexpr bool has(std::uint32_t state, std::uint32_t mask) { return (state & mask) == mask; }
}  // namespace state_bits

struct StateBitName {
  std::uint32_t mask;
  std::string_view name;  // snake_case: "flying", "command_ack", "com_watchdog", ...
};
// All 32 bits, bit 0 first.
std::span<const StateBitName> state_bit_names();
// Name of one bit (0..31), "" otherwise.
std::string_view state_bit_name(unsigned bit);

// Major control state: the high 16 bits of the demo block's ctrl_state.
enum class CtrlState : std::uint16_t {
  kDefault = 0,
  kInit = 1,
  kLanded = 2,
  kFlying = 3,  // moving under progressive commands
  kHovering = 4,
  kTest = 5,
  kTakingOff = 6,  // TRANS_TAKEOFF
  kGotoFix = 7,
  kLanding = 8,  // TRANS_LANDING
  kLooping = 9,  // flip / animation
};

// Minor control states (low 16 bits), per major state (ARDroneLib control_states.h).
namespace flying_minor {
enum : std::uint16_t {
  kOk,
  kLostAlt,
  kLostAltGoDown,
  kAltOutZone,
  kCombinedYaw,
  kBrake,
  kNoVision
};
}
namespace hovering_minor {
enum : std::uint16_t {
  kOk,
  kYaw,
  kYawLostAlt,
  kYawLostAltGoDown,
  kAltOutZone,
  kYawAltOutZone,
  kLostAlt,
  kLostAltGoDown,
  kLostCom,  // commands stopped: the drone hovers in place
  kLostComLostAlt,
  kLostComLostAltTooLong,
  kLostComAltOk,
  kMagnetoCalib,
  kDemo,
};
}
namespace takeoff_minor {
enum : std::uint16_t { kGround, kAuto };
}
namespace landing_minor {
enum : std::uint16_t { kClosedLoop, kOpenLoop, kOpenLoopFast };
}

constexpr std::uint16_t ctrl_major(std::uint32_t ctrl_state) {
  return static_cast<std::uint16_t>(ctrl_state >> 16);
}
constexpr std::uint16_t ctrl_minor(std::uint32_t ctrl_state) {
  return static_cast<std::uint16_t>(ctrl_state & 0xffffu);
}
constexpr std::uint32_t make_ctrl_state(CtrlState major, std::uint16_t minor = 0) {
  return static_cast<std::uint32_t>(major) << 16 | minor;
}

// "default", "init", "landed", "flying", "hovering", "test", "taking_off",
// "goto_fix", "landing", "looping"; "unknown" for other values.
std::string_view ctrl_state_name(std::uint16_t major);
// Minor state name in the table of its major state (docs/protocols/ardrone.md §5.5), e.g.
// (hovering, 8) -> "lost_com"; "ok" where the major state has no table and
// the minor is 0; "unknown" otherwise.
std::string_view ctrl_minor_name(std::uint16_t major, std::uint16_t minor);

// True for the states in which clearing the take-off bit would land the drone:
// flying, hovering, taking off, goto-fix and looping (docs/protocols/ardrone.md §7 step 3).
constexpr bool is_airborne(std::uint16_t major) {
  const auto s = static_cast<CtrlState>(major);
  return s == CtrlState::kFlying || s == CtrlState::kHovering || s == CtrlState::kTakingOff ||
         s == CtrlState::kGotoFix || s == CtrlState::kLooping;
}

}  // namespace quadtrack::ardrone
