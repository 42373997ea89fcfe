#include "quadtrack/mocap/vrpn_tracker.hpp"

#include <cmath>

#include "vrpn_bytes.hpp"

namespace quadtrack::mocap::vrpn {
namespace {

// Reads `count` doubles starting at payload offset 8; false if any is not finite.
template <std::size_t N>
bool read_doubles(const std::uint8_t* p, std::array<double, N>& out) {
  bool finite = true;
  for (std::size_t i = 0; i < N; ++i) {
    out[i] = detail::read_f64(p + 8 * i);
    finite = finite && std::isfinite(out[i]);
  }
  return finite;
}

template <std::size_t N>
void write_doubles(std::uint8_t* p, const std::array<double, N>& values) {
  for (std::size_t i = 0; i < N; ++i) detail::write_f64(p + 8 * i, values[i]);
}

void write_sensor(std::uint8_t* p, std::int32_t sensor) {
  detail::write_i32(p, sensor);
  detail::write_i32(p + 4, sensor);  // the filler: the reference repeats the sensor
}

// Velocity and Acceleration share one layout: sensor, filler, v[3], q[4], dt.
template <typename Report, Vector3 Report::*kVector>
Error decode_vector_quat_dt(std::span<const std::uint8_t> payload, Report& out) {
  if (payload.size() != kVelocityPayloadSize) return Error::kBadTrackerSize;
  std::array<double, 8> values{};
  if (!read_doubles(payload.data() + 8, values)) return Error::kNonFinite;
  Report report;
  report.sensor = detail::read_i32(payload.data());
  auto& vector = report.*kVector;
  for (std::size_t i = 0; i < 3; ++i) vector[i] = values[i];
  for (std::size_t i = 0; i < 4; ++i) report.quat[i] = values[3 + i];
  report.dt = values[7];
  out = report;
  return Error::kNone;
}

template <typename Report, Vector3 Report::*kVector>
void encode_vector_quat_dt(const Report& report, std::uint8_t* p) {
  write_sensor(p, report.sensor);
  write_doubles(p + 8, report.*kVector);
  write_doubles(p + 32, report.quat);
  detail::write_f64(p + 64, report.dt);
}

}  // namespace

Error decode_pos_quat(std::span<const std::uint8_t> payload, PosQuat& out) {
  if (payload.size() != kPosQuatPayloadSize) return Error::kBadTrackerSize;
  std::array<double, 7> values{};
  if (!read_doubles(payload.data() + 8, values)) return Error::kNonFinite;
  out.sensor = detail::read_i32(payload.data());
  for (std::size_t i = 0; i < 3; ++i) out.pos[i] = values[i];
  for (std::size_t i = 0; i < 4; ++i) out.quat[i] = values[3 + i];
  return Error::kNone;
}

Error decode_velocity(std::span<const std::uint8_t> payload, Velocity& out) {
  return decode_vector_quat_dt<Velocity, &Velocity::vel>(payload, out);
}

Error decode_acceleration(std::span<const std::uint8_t> payload, Acceleration& out) {
  return decode_vector_quat_dt<Acceleration, &Acceleration::acc>(payload, out);
}

void encode_pos_quat(const PosQuat& report, std::span<std::uint8_t, kPosQuatPayloadSize> out) {
  write_sensor(out.data(), report.sensor);
  write_doubles(out.data() + 8, report.pos);
  write_doubles(out.data() + 32, report.quat);
}

void encode_velocity(const Velocity& report, std::span<std::uint8_t, kVelocityPayloadSize> out) {
  encode_vector_quat_dt<Velocity, &Velocity::vel>(report, out.data());
}

void encode_acceleration(const Acceleration& report,
                         std::span<std::uint8_t, kAccelerationPayloadSize> out) {
  encode_vector_quat_dt<Acceleration, &Acceleration::acc>(report, out.data());
}

}  // namespace quadtrack::mocap::vrpn
