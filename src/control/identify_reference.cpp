#include "quadtrack/control/identify_reference.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/control/mission_schema.hpp"

namespace quadtrack::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kAxes = 4;             // x, y, z, yaw, in this order
constexpr int kSegmentsPerAxis = 6;  // start, +A, start, -A, start, chirp
// z and yaw are rate-level in eq. (3): their chirp amplitude keeps the
// reference's rate at most this (well inside climb_gain 1 m/s, yaw_rate_gain 1.6 rad/s).
constexpr double kChirpClimbMps = 0.3;
constexpr double kChirpYawRadS = 0.8;
constexpr double kTaperS = 0.3;  // the chirp fades in and out over this (continuous reference)
const char* const kAxisNames[3] = {"x", "y", "z"};

}  // namespace

IdentifySettings IdentifySettings::from_config(const config::Config& c, const std::string& prefix,
                                               bool validate_fence) {
  const config::SchemaReader r(c, kIdentifySchema, prefix);
  IdentifySettings s;
  const auto p = r.list<3>("start");
  s.start = Target(p[0], p[1], p[2], r.number("yaw_rad"));
  s.step_m = r.number("step_m");
  s.step_z_m = r.number("step_z_m");
  s.step_yaw_rad = r.number("step_yaw_rad");
  s.hold_s = r.number("hold_s");
  s.chirp_s = r.number("chirp_s");
  const auto f = r.list<2>("chirp_hz");
  if (!(f[1] > f[0]))
    throw config::ConfigError(r.key("chirp_hz"),
                              "expected [start, end] with end above start (Hz, each [0.05, 5])");
  s.chirp_start_hz = f[0];
  s.chirp_end_hz = f[1];
  s.chirp_accel_mps2 = r.number("chirp_accel_mps2");
  s.fence_margin_m = r.number("fence_margin_m");

  s.fence = FenceBox::from_config(c);
  if (validate_fence && s.fence.enabled) {
    const FenceBox box = s.fence.shrunk(s.fence_margin_m);
    const double amplitude[3] = {s.step_m, s.step_m, s.step_z_m};
    for (int i = 0; i < 3; ++i) {
      const double a = s.start(i) - amplitude[i], b = s.start(i) + amplitude[i];
      if (a < box.min(i) || b > box.max(i)) {
        throw config::ConfigError(
            r.key(i < 2 ? "step_m" : "step_z_m"),
            "the flight reaches " + std::string(kAxisNames[i]) + " in [" + std::to_string(a) +
                ", " + std::to_string(b) + "] m (start " + std::to_string(s.start(i)) + " +- " +
                std::to_string(amplitude[i]) + "), outside the geofence minus fence_margin_m [" +
                std::to_string(box.min(i)) + ", " + std::to_string(box.max(i)) + "] m");
      }
    }
  }
  return s;
}

double IdentifyReference::offset(int axis, double tau, int& segment) const {
  const double h = s_.hold_s;
  const double amplitude = axis < 2 ? s_.step_m : (axis == 2 ? s_.step_z_m : s_.step_yaw_rad);
  const int piece = std::min(static_cast<int>(tau / h), 5);
  segment = axis * kSegmentsPerAxis + piece;
  switch (piece) {
    case 1:
      return amplitude;
    case 3:
      return -amplitude;
    case 5:
      break;
    default:
      return 0.0;
  }
  // The chirp: f(t) = f0 + (f1 - f0) t / T, phase 2 pi (f0 t + (f1 - f0) t^2 / 2T).
  const double t = std::clamp(tau - 5.0 * h, 0.0, s_.chirp_s);
  const double f0 = s_.chirp_start_hz, f1 = s_.chirp_end_hz, T = s_.chirp_s;
  const double f = f0 + (f1 - f0) * t / T;
  const double omega = 2.0 * kPi * f;
  double a = amplitude;
  if (axis < 2) a = std::min(a, s_.chirp_accel_mps2 / (omega * omega));
  if (axis == 2) a = std::min(a, kChirpClimbMps / omega);
  if (axis == 3) a = std::min(a, kChirpYawRadS / omega);
  const double taper = std::clamp(std::min(t, T - t) / kTaperS, 0.0, 1.0);
  return a * taper * std::sin(2.0 * kPi * (f0 * t + 0.5 * (f1 - f0) * t * t / T));
}

ReferenceSample IdentifyReference::sample(double t) const {
  ReferenceSample r;
  r.w = s_.start;
  const double slot = s_.axis_duration_s();
  if (!(t > 0.0)) return r;  // before the start (and NaN): the start point
  const int axis = static_cast<int>(std::min(t / slot, static_cast<double>(kAxes)));
  if (axis >= kAxes) {
    r.segment = kAxes * kSegmentsPerAxis;
    r.finished = t >= s_.duration_s();
    return r;
  }
  const double tau = t - axis * slot;
  r.w(axis) += offset(axis, tau, r.segment);
  if (r.segment % kSegmentsPerAxis == 5) {
    // The chirp's rate, for the feed-forwards (the steps have none).
    constexpr double kH = 1e-4;
    int unused = 0;
    r.w_dot(axis) = (offset(axis, tau + kH, unused) - offset(axis, tau - kH, unused)) / (2.0 * kH);
  }
  return r;
}

}  // namespace quadtrack::control
