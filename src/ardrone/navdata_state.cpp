#include "quadtrack/ardrone/navdata_state.hpp"

#include <array>

namespace quadtrack::ardrone {
namespace detail {
namespace {

using namespace state_bits;
constexpr std::array<StateBitName, 32> kStateBitNames = {{
    {kFlying, "flying"},
    {kVideo, "video"},
    {kVision, "vision"},
    {kControlAlgo, "control_algo"},
    {kAltitudeControl, "altitude_control"},
    {kUserFeedbackStart, "user_feedback_start"},
    {kCommandAck, "command_ack"},
    {kCamera, "camera"},
    {kTravelling, "travelling"},
    {kUsb, "usb"},
    {kNavdataDemo, "navdata_demo"},
    {kNavdataBootstrap, "navdata_bootstrap"},
    {kMotors, "motors"},
    {kComLost, "com_lost"},
    {kSoftwareFault, "software_fault"},
    {kVbatLow, "vbat_low"},
    {kUserEmergency, "user_emergency"},
    {kTimerElapsed, "timer_elapsed"},
    {kMagnetoNeedsCalib, "magneto_needs_calib"},
    {kAnglesOutOfRange, "angles_out_of_range"},
    {kWind, "wind"},
    {kUltrasound, "ultrasound"},
    {kCutout, "cutout"},
    {kPicVersion, "pic_version"},
    {kAtcodecThread, "atcodec_thread"},
    {kNavdataThread, "navdata_thread"},
    {kVideoThread, "video_thread"},
    {kAcqThread, "acq_thread"},
    {kCtrlWatchdog, "ctrl_watchdog"},
    {kAdcWatchdog, "adc_watchdog"},
    {kComWatchdog, "com_watchdog"},
    {kEmergency, "emergency"},
}};

constexpr std::string_view kMajorNames[] = {"default",  "init",   "landed",     "flying",
                                            "hovering", "test",   "taking_off", "goto_fix",
                                            "landing",  "looping"};
constexpr std::string_view kFlyingMinor[] = {
    "ok", "lost_alt", "lost_alt_go_down", "alt_out_zone", "combined_yaw", "brake", "no_vision"};
constexpr std::string_view kHoveringMinor[] = {"ok",
                                               "yaw",
                                               "yaw_lost_alt",
                                               "yaw_lost_alt_go_down",
                                               "alt_out_zone",
                                               "yaw_alt_out_zone",
                                               "lost_alt",
                                               "lost_alt_go_down",
                                               "lost_com",
                                               "lost_com_lost_alt",
                                               "lost_com_lost_alt_too_long",
                                               "lost_com_alt_ok",
                                               "magneto_calib",
                                               "demo"};
constexpr std::string_view kTakeoffMinor[] = {"ground", "auto"};
constexpr std::string_view kLandingMinor[] = {"closed_loop", "open_loop", "open_loop_fast"};

template <std::size_t N>
std::string_view lookup(const std::string_view (&names)[N], std::uint16_t index) {
  return index < N ? names[index] : std::string_view{"unknown"};
}

}  // namespace
}  // namespace detail

std::span<const StateBitName> state_bit_names() { return detail::kStateBitNames; }

std::string_view state_bit_name(unsigned bit) {
  return bit < 32 ? detail::kStateBitNames[bit].name : std::string_view{};
}

std::string_view ctrl_state_name(std::uint16_t major) {
  return detail::lookup(detail::kMajorNames, major);
}

std::string_view ctrl_minor_name(std::uint16_t major, std::uint16_t minor) {
  switch (static_cast<CtrlState>(major)) {
    case CtrlState::kFlying:
      return detail::lookup(detail::kFlyingMinor, minor);
    case CtrlState::kHovering:
      return detail::lookup(detail::kHoveringMinor, minor);
    case CtrlState::kTakingOff:
      return detail::lookup(detail::kTakeoffMinor, minor);
    case CtrlState::kLanding:
      return detail::lookup(detail::kLandingMinor, minor);
    default:
      return minor == 0 ? "ok" : "unknown";
  }
}

}  // namespace quadtrack::ardrone
