// vrpn_Tracker payloads (docs/protocols/vrpn.md §8): sensor (int32), a filler int32 (the
// sender repeats the sensor; ignored), then big-endian IEEE-754 doubles.
// Quaternions are (x, y, z, w), w last.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "quadtrack/mocap/vrpn_error.hpp"

namespace quadtrack::mocap::vrpn {

inline constexpr std::string_view kPosQuatType = "vrpn_Tracker Pos_Quat";
inline constexpr std::string_view kVelocityType = "vrpn_Tracker Velocity";
inline constexpr std::string_view kAccelerationType = "vrpn_Tracker Acceleration";

inline constexpr std::size_t kPosQuatPayloadSize = 64;       // sensor, filler, pos[3], quat[4]
inline constexpr std::size_t kVelocityPayloadSize = 72;      // sensor, filler, vel[3], quat[4], dt
inline constexpr std::size_t kAccelerationPayloadSize = 72;  // sensor, filler, acc[3], quat[4], dt

using Quaternion = std::array<double, 4>;  // x, y, z, w
using Vector3 = std::array<double, 3>;

struct PosQuat {
  std::int32_t sensor = 0;
  Vector3 pos{0, 0, 0};         // m, in the tracker's frame
  Quaternion quat{0, 0, 0, 1};  // sensor orientation in the tracker's frame
  friend bool operator==(const PosQuat&, const PosQuat&) = default;
};

struct Velocity {
  std::int32_t sensor = 0;
  Vector3 vel{0, 0, 0};         // m/s
  Quaternion quat{0, 0, 0, 1};  // rotation made over dt
  double dt = 0;                // s
  friend bool operator==(const Velocity&, const Velocity&) = default;
};

struct Acceleration {
  std::int32_t sensor = 0;
  Vector3 acc{0, 0, 0};         // m/s^2
  Quaternion quat{0, 0, 0, 1};  // angular acceleration as a rotation over dt
  double dt = 0;                // s
  friend bool operator==(const Acceleration&, const Acceleration&) = default;
};

// Decoders: the payload must have exactly the size above (kBadTrackerSize)
// and only finite numbers (kNonFinite). `out` is untouched on error.
Error decode_pos_quat(std::span<const std::uint8_t> payload, PosQuat& out);
Error decode_velocity(std::span<const std::uint8_t> payload, Velocity& out);
Error decode_acceleration(std::span<const std::uint8_t> payload, Acceleration& out);

// Encoders write the payload (the filler repeats the sensor, as the reference does).
void encode_pos_quat(const PosQuat& report, std::span<std::uint8_t, kPosQuatPayloadSize> out);
void encode_velocity(const Velocity& report, std::span<std::uint8_t, kVelocityPayloadSize> out);
void encode_acceleration(const Acceleration& report,
                         std::span<std::uint8_t, kAccelerationPayloadSize> out);

}  // namespace quadtrack::mocap::vrpn
