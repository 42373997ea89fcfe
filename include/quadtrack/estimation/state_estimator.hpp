// The controller's state x = [x, y, z, psi, vx_V, vy_V] from measurements:
// world poses (motion capture: position, yaw, timestamp) and, when available,
// the drone's own vehicle-frame velocities (navdata), with the commands sent.
//
// Two estimators, by config (`control.estimator.type`):
// - kalman: an extended Kalman filter on eq. (3) (kalman_filter.hpp) with the
//   commands sent as its input; velocity comes from the model and all poses.
// - differencing: velocity is a difference of successive positions, low-pass
//   filtered in the world frame and rotated into the vehicle frame with the
//   latest yaw.
// Either may predict its estimate forward by latency_compensation_s with the
// model and the commands already sent (they act on the vehicle that much later).
// Yaw is unwrapped so the state stays continuous across +-pi. Non-finite or
// out-of-order samples are rejected and counted, and so are poses out of the
// vehicle's reach (jump_gate.hpp: a corrupted datagram that still decodes);
// a refused pose does not make the estimate fresh. The estimate says how old
// its inputs are so the caller can fail safe.
#pragma once

#include <cstdint>
#include <string>

#include "quadtrack/estimation/command_history.hpp"
#include "quadtrack/estimation/jump_gate.hpp"
#include "quadtrack/estimation/kalman_filter.hpp"
#include "quadtrack/estimation/measurement.hpp"
#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::estimation {

using model::State;

enum class EstimatorType : std::uint8_t {
  kKalman,        // extended Kalman filter on eq. (3) with the commands sent as input
  kDifferencing,  // filtered differencing of mocap positions
};

enum class VelocitySource : std::uint8_t {
  kMocap,    // filtered differencing of mocap positions only
  kNavdata,  // the drone's velocities only
  kAuto,     // navdata while fresh, else mocap differencing
};

enum class MeasurementResult : std::uint8_t {
  kNone,  // no measurement of this kind in this update
  kAccepted,
  kAcceptedAfterGap,  // accepted; the gap was too long, differencing restarted
  kNonFinite,         // rejected: NaN or infinite field
  kNotNewer,          // rejected: timestamp not after the previous sample
  kJump,              // rejected: out of the vehicle's reach of the last accepted pose
  kRelocated,  // accepted after refused poses agreed elsewhere for relocate_s: estimate restarted
};

// The pose counts as received (fresh): accepted, after a gap or re-located.
constexpr bool accepted(MeasurementResult result) {
  return result == MeasurementResult::kAccepted || result == MeasurementResult::kAcceptedAfterGap ||
         result == MeasurementResult::kRelocated;
}

enum class EstimateStatus : std::uint8_t {
  kOk,
  kNoPose,         // no pose received yet
  kPoseStale,      // last pose older than pose_timeout_s
  kVelocityStale,  // no usable velocity from the configured source
  kNotFinite,  // the Kalman filter became non-finite (absurd input); it restarts at the next pose
};

const char* to_string(EstimatorType type);
const char* to_string(VelocitySource source);
const char* to_string(MeasurementResult result);
const char* to_string(EstimateStatus status);

struct EstimatorSettings {
  EstimatorType type = EstimatorType::kKalman;
  VelocitySource velocity_source = VelocitySource::kAuto;
  // first-order low-pass on differenced velocity
  double velocity_cutoff_hz = kEstimatorSchema.number("velocity_cutoff_hz");
  // Poses closer than min_dt_s are taken for position but not differenced
  // (jitter would amplify noise); a gap above max_dt_s restarts differencing.
  double min_dt_s = kEstimatorSchema.number("min_dt_s");
  double max_dt_s = kEstimatorSchema.number("max_dt_s");
  // older pose: estimate is stale
  double pose_timeout_s = kEstimatorSchema.number("pose_timeout_s");
  // older navdata velocity: not used
  double velocity_timeout_s = kEstimatorSchema.number("velocity_timeout_s");
  // The estimate is predicted this far ahead of its time (0: none), s.
  double latency_compensation_s = kEstimatorSchema.number("latency_compensation_s");
  KalmanSettings kalman;
  JumpGateSettings jump_gate;
  model::ModelParameters model;  // the prediction model (the controller sets the top-level model.*)

  // Reads `<prefix>.type`, `<prefix>.velocity_source`, `<prefix>.velocity_cutoff_hz`, ...,
  // `<prefix>.kalman.*`, `<prefix>.jump_gate.*`; not the model (ControllerSettings::from_config
  // copies it in).
  static EstimatorSettings from_config(const config::Config& config, const std::string& prefix);
};

// One update's measurements and the command in effect since the previous one.
struct EstimatorInput {
  double t_s = 0;         // estimate wanted at this time (controller's clock)
  bool has_pose = false;  // a new mocap pose
  PoseMeasurement pose;
  bool has_velocity = false;  // a new navdata velocity
  VelocityMeasurement velocity;
  model::Control u = model::Control::Zero();  // the command sent after the previous update
};

struct Estimate {
  State x = State::Zero();
  EstimateStatus status = EstimateStatus::kNoPose;
  double pose_age_s = 0;
  bool velocity_from_navdata = false;
  MeasurementResult pose_result = MeasurementResult::kNone;      // of input.pose
  MeasurementResult velocity_result = MeasurementResult::kNone;  // of input.velocity
};

struct EstimatorCounters {
  std::uint64_t poses = 0;
  std::uint64_t velocities = 0;
  std::uint64_t rejected_non_finite = 0;
  std::uint64_t rejected_not_newer = 0;
  std::uint64_t gaps = 0;
  std::uint64_t rejected_jump = 0;  // poses out of reach (jump_gate.hpp)
  std::uint64_t relocations = 0;    // restarts where refused poses agreed
};

class StateEstimator {
 public:
  explicit StateEstimator(const EstimatorSettings& settings = {});

  // Takes the input's measurements (each accepted or rejected and counted; the
  // verdicts are in output) and gives the state at input.t_s. Allocates nothing.
  EstimateStatus update(const EstimatorInput& input, Estimate& output);

  void reset();
  const EstimatorCounters& counters() const { return counters_; }
  const EstimatorSettings& settings() const { return settings_; }

 private:
  MeasurementResult add_pose(const PoseMeasurement& pose);
  MeasurementResult add_velocity(const VelocityMeasurement& velocity);
  EstimateStatus estimate(double t_s, Estimate& out) const;

  void add_pose_kalman(const PoseMeasurement& pose, bool after_gap);
  void add_velocity_kalman(const VelocityMeasurement& velocity);

  EstimatorSettings settings_;
  EstimatorCounters counters_;
  model::QuadrotorModel model_;
  CommandHistory commands_;
  bool has_update_t_ = false;
  double update_t_ = 0;  // time of the previous update (when its command was sent)

  JumpGate jump_gate_;
  KalmanFilter kalman_;
  int kalman_poses_ = 0;  // poses fused since the filter started (2: velocity observed)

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
