// A simulated target body for the follow mission (config section
// `sim.target`): something that moves in ways the controller does not know in
// advance. `quadtrack-sim serve` publishes it as a second VRPN tracker;
// `quadtrack-sim run` feeds it to the controller in-process. Paths:
//   square       the paper's square at speed_mps (endless), heading along it;
//   random_walk  a seeded random walk: an acceleration of at most
//                max_accel_mps2 that changes direction at random times, speed
//                at most speed_mps, kept inside the area;
//   csv          rows t,x,y,z,psi (control::CsvReference), held at the end;
//   ground_robot drives straight at speed_mps (accelerating and braking at
//                max_accel_mps2), stops and turns on the spot at turn_rate at
//                random times (and before it would leave the area).
// Faults on the observed pose (not the truth): a blackout (no pose) and a
// jump (an offset, as a swapped marker set), each a window of target time.
// Target time is the flight's time in `run` and the time since the drone's
// first take-off in `serve` (the target waits at its start before that).
// Pure and deterministic for a seed; advance() allocates nothing.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>

#include "quadtrack/control/reference/reference.hpp"
#include "quadtrack/sim/faults/sim_faults.hpp"
#include "quadtrack/sim/flight/target_path_schema.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::sim {

enum class TargetPathType : std::uint8_t { kSquare, kRandomWalk, kCsv, kGroundRobot };
const char* to_string(TargetPathType type);

struct TargetPathSettings {
  bool enabled = kTargetPathSchema.flag("enabled");
  std::string tracker{
      kTargetPathSchema.text("tracker")};  // the VRPN tracker name `serve` publishes it under
  TargetPathType path = TargetPathType::kRandomWalk;
  // square: along it; random walk: bound; ground robot: cruise
  double speed_mps = kTargetPathSchema.number("speed_mps");
  // random walk and ground robot
  double max_accel_mps2 = kTargetPathSchema.number("max_accel_mps2");
  std::uint64_t seed = kTargetPathSchema.integer("seed");
  std::array<double, 2> start =
      kTargetPathSchema.list<2>("start");  // m; the square's first corner, or the start point
  double height_m = kTargetPathSchema.number("height_m");  // z of the target (a ground robot: 0)
  double yaw_rad = kTargetPathSchema.number("yaw_rad");    // initial heading
  std::array<double, 2> area_min =
      kTargetPathSchema.list<2>("area_min_m");  // m; where random walk and ground robot roam
  std::array<double, 2> area_max = kTargetPathSchema.list<2>("area_max_m");
  double square_side_m = kTargetPathSchema.number("square_side_m");
  std::string csv_file;  // resolved against the config file's folder
  // random walk: mean time between acceleration changes
  double change_s = kTargetPathSchema.number("change_s");
  double turn_rate_rad_s = kTargetPathSchema.number("turn_rate_rad_s");  // ground robot
  // ground robot: mean time between turns
  double mean_straight_s = kTargetPathSchema.number("mean_straight_s");
  // std. dev. per axis on the observed position
  double position_noise_m = kTargetPathSchema.number("position_noise_m");
  FaultWindow blackout;  // no observed pose
  FaultWindow jump;      // the observed pose is offset by jump_offset_m
  std::array<double, 3> jump_offset_m = kTargetPathSchema.list<3>("jump.offset_m");

  // Reads `<prefix>.*`; throws config::ConfigError naming the key.
  static TargetPathSettings from_config(const config::Config& config,
                                        const std::string& prefix = "sim.target");
};

struct TargetTruth {
  control::Target pose = control::Target::Zero();      // [x, y, z, psi], world frame
  control::Target velocity = control::Target::Zero();  // d/dt of pose
};

class TargetPath {
 public:
  // Throws config::ConfigError (key under sim.target) if the CSV cannot be read.
  explicit TargetPath(const TargetPathSettings& settings);
  ~TargetPath();

  // The truth at target time t_s (calls must not go back in time; an earlier
  // t_s returns the current truth). Integrates in steps of at most 5 ms.
  const TargetTruth& advance(double t_s);
  const TargetTruth& truth() const { return truth_; }
  // What the mocap system would see now: the truth with noise and the jump,
  // nullopt during a blackout.
  std::optional<control::Target> observe();
  const TargetPathSettings& settings() const { return settings_; }

 private:
  void step(double h);
  void step_random_walk(double h);
  void step_ground_robot(double h);
  double exponential(double mean);
  bool heading_out(double stop_m) const;  // the stopping point ahead is outside the area

  TargetPathSettings settings_;
  std::unique_ptr<control::Reference> planned_;  // square, csv
  TargetTruth truth_;
  double t_ = 0;
  std::mt19937_64 rng_;        // the path's own randomness
  std::mt19937_64 noise_rng_;  // the observation noise (so noise does not change the path)
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
  // Random walk.
  std::array<double, 2> accel_{0.0, 0.0};
  double next_change_s_ = 0;
  // Ground robot.
  enum class Robot : std::uint8_t { kDriving, kBraking, kTurning } robot_ = Robot::kDriving;
  double speed_ = 0;
  double next_turn_s_ = 0;
  double turn_left_rad_ = 0;  // still to turn (signed)
  bool returning_ = false;    // stopped at the area's edge: turn toward its centre
};

}  // namespace quadtrack::sim
