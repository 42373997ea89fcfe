// The controller's state x = [x, y, z, psi, vx_V, vy_V] from measurements:
// world poses (motion capture: position, yaw, timestamp) and, when available,
// the drone's own vehicle-frame velocities (navdata).
//
// Velocity from mocap is a difference of successive positions, low-pass
// filtered in the world frame and rotated into the vehicle frame with the
// latest yaw. Yaw is unwrapped so the state stays continuous across +-pi.
// Non-finite or out-of-order samples are rejected and counted; the estimate
// says how old its inputs are so the caller can fail safe.
#pragma once

#include <cstdint>
#include <string>

#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::estimation {

using model::State;

// A world-frame pose (W: x forward, y left, z up; psi counter-clockwise).
struct PoseMeasurement {
  double t_s = 0;  // measurement time on the controller's clock
  double x = 0, y = 0, z = 0;
  double psi = 0;  // rad, any branch
};

// Vehicle-frame velocity as the drone reports it.
struct VelocityMeasurement {
  double t_s = 0;
  double vx_V = 0, vy_V = 0;  // m/s
};

enum class VelocitySource : std::uint8_t {
  kMocap,    // filtered differencing of mocap positions only
  kNavdata,  // the drone's velocities only
  kAuto,     // navdata while fresh, else mocap differencing
};

enum class MeasurementResult : std::uint8_t {
  kAccepted,
  kAcceptedAfterGap,  // accepted; the gap was too long, differencing restarted
  kNonFinite,         // rejected: NaN or infinite field
  kNotNewer,          // rejected: timestamp not after the previous sample
};

enum class EstimateStatus : std::uint8_t {
  kOk,
  kNoPose,         // no pose received yet
  kPoseStale,      // last pose older than pose_timeout_s
  kVelocityStale,  // no usable velocity from the configured source
};

const char* to_string(VelocitySource source);
const char* to_string(MeasurementResult result);
const char* to_string(EstimateStatus status);

struct EstimatorSettings {
  VelocitySource velocity_source = VelocitySource::kAuto;
  double velocity_cutoff_hz = 10.0;  // first-order low-pass on differenced velocity
  // Poses closer than min_dt_s are taken for position but not differenced
  // (jitter would amplify noise); a gap above max_dt_s restarts differencing.
  double min_dt_s = 0.002;
  double max_dt_s = 0.2;
  double pose_timeout_s = 0.25;      // older pose: estimate is stale
  double velocity_timeout_s = 0.25;  // older navdata velocity: not used

  // Reads `<prefix>.velocity_source`, `<prefix>.velocity_cutoff_hz`, ...
  static EstimatorSettings from_config(const config::Config& config, const std::string& prefix);
};

struct Estimate {
  State x = State::Zero();
  EstimateStatus status = EstimateStatus::kNoPose;
  double pose_age_s = 0;
  bool velocity_from_navdata = false;
};

struct EstimatorCounters {
  std::uint64_t poses = 0;
  std::uint64_t velocities = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_not_newer = 0;
  std::uint64_t gaps = 0;
};

class StateEstimator {
 public:
  explicit StateEstimator(const EstimatorSettings& settings = {});

  MeasurementResult add_pose(const PoseMeasurement& pose);
  MeasurementResult add_velocity(const VelocityMeasurement& velocity);
  // The state at time t_s (the latest values; ages measured to t_s).
  EstimateStatus estimate(double t_s, Estimate& out) const;

  void reset();
  const EstimatorCounters& counters() const { return counters_; }
  const EstimatorSettings& settings() const { return settings_; }

 private:
  EstimatorSettings settings_;
  EstimatorCounters counters_;

  bool has_pose_ = false;
  PoseMeasurement pose_;  // latest, psi unwrapped
  // Differencing anchor and filtered world-frame velocity.
  bool has_anchor_ = false;
  double anchor_t_ = 0, anchor_x_ = 0, anchor_y_ = 0;
  bool has_mocap_velocity_ = false;
  double vx_W_ = 0, vy_W_ = 0;

  bool has_velocity_ = false;
  VelocityMeasurement velocity_;
};

}  // namespace quadtrack::estimation
