// Is the drone the model the controller predicts with? Compares, in flight,
// how the measured horizontal velocity changes with what eq. (3) says the
// commands sent should have done, and warns when the measured response stays
// off by more than a ratio for hold_s (again at most every repeat_s): a
// drone whose PCMD gain is 2x the model's (another control:euler_angle_max,
// another hull) flies a stiff preset at saturation. What to do is to identify
// it: tools/quadtrack-identify on the flight log.
//
// How: the flight is cut into blocks of block_s. Over two adjacent blocks
// A = [T0, T1] and B = [T1, T2], with a triangle weight that rises from 0 at
// T0 to 1 at T1 and falls to 0 at T2, eq. (3) integrates exactly to
//   (p2 - p1)/|B| - (p1 - p0)/|A|  =  damping (mean_B p - mean_A p) + gain U
// (vehicle frame; p the measured positions, mean_* their block means, U the
// triangle-weighted integral of the commands): positions only, no
// differentiated noise. The measured gain ratio is the least-squares slope of
// the left side (minus the damping term) on the model's gain U, with
// exponential forgetting over window_s; it counts only once the model's
// predicted velocity changes are large enough to judge (min_excitation_mps)
// and the ratio is known to 20 % (its standard error).
// Pure: virtual time, no I/O, no allocation.
#pragma once

#include <Eigen/Core>

#include "quadtrack/control/controller_schema.hpp"
#include "quadtrack/estimation/measurement.hpp"
#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::control {

struct MismatchSettings {
  bool enabled = kControllerSchema.flag("mismatch.enabled");
  // warn when measured / model gain > this or < 1 / this
  double ratio_limit = kControllerSchema.number("mismatch.ratio_limit");
  double hold_s = kControllerSchema.number("mismatch.hold_s");  // ... continuously for this long
  // at most one warning per this long (a reminder while it stays off)
  double repeat_s = kControllerSchema.number("mismatch.repeat_s");
  double window_s = 4.0;  // forgetting time of the ratio estimate
  double block_s = 0.25;  // one block (two make one comparison)
  // Excitation needed to judge: the model's velocity changes, squared and
  // summed over the window, at least those of 8 comparisons of this size.
  double min_excitation_mps = 0.02;
};

struct MismatchInput {
  double t_s = 0;
  bool active = false;    // the controller flew this tick (result ok): u acts as eq. (3) says
  bool has_pose = false;  // a new accepted mocap pose this tick
  estimation::PoseMeasurement pose;
  model::Control u = model::Control::Zero();  // the command sent this tick (acts from t_s)
};

struct MismatchStatus {
  bool valid = false;     // enough excitation to judge: ratio means something
  double gain_ratio = 0;  // measured / model horizontal gain (valid only)
  bool off = false;       // valid and outside [1 / ratio_limit, ratio_limit]
  double off_s = 0;       // how long it has been off
  bool warn = false;      // this tick: warn now (off for hold_s; at most once per repeat_s)
};

class MismatchMonitor {
 public:
  MismatchMonitor(const MismatchSettings& settings, const model::ModelParameters& model)
      : s_(settings), model_(model) {}

  // One tick; fills `status`. Allocates nothing.
  void update(const MismatchInput& in, MismatchStatus& status);
  void reset();
  const MismatchSettings& settings() const { return s_; }

 private:
  struct Block {
    double t_start = 0, t_end = 0;
    Eigen::Vector2d p_start = Eigen::Vector2d::Zero();  // world x, y at t_start
    double yaw_start = 0;
    Eigen::Vector2d p_sum = Eigen::Vector2d::Zero();  // integral of p dt (ZOH of the poses)
    Eigen::Vector2d s0 = Eigen::Vector2d::Zero();     // integral of u dt (u_f, u_s)
    Eigen::Vector2d s1 = Eigen::Vector2d::Zero();     // integral of u (t - t_start) dt
  };
  void restart_chain();
  void close_block(const estimation::PoseMeasurement& pose);

  MismatchSettings s_;
  model::ModelParameters model_;
  // The running chain: the block being filled and the one before it.
  double last_t_ = 0;
  model::Control last_u_ = model::Control::Zero();
  bool has_block_ = false, has_previous_ = false;
  Block block_, previous_;
  Eigen::Vector2d last_p_ = Eigen::Vector2d::Zero();
  // The estimate: forgetting sums of x y, x x and a count.
  double sxy_ = 0, sxx_ = 0, syy_ = 0, count_ = 0;
  // Warnings.
  bool off_ = false, has_warned_ = false;
  double off_since_ = 0, last_warn_t_ = 0;
};

}  // namespace quadtrack::control
