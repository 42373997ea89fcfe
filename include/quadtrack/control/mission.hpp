// The `mission` config section and the reference it describes: hover, ramp
// (eq. 9), square (the paper's experiment), waypoints, a CSV trajectory, or
// follow (a live target: control/follow/follow_reference.hpp) or identify
// (an excitation flight for tools/quadtrack-identify: identify_reference.hpp).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "quadtrack/control/follow/follow_reference.hpp"
#include "quadtrack/control/identify_reference.hpp"
#include "quadtrack/control/reference/reference.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::control {

enum class MissionType { kHover, kRamp, kSquare, kWaypoints, kCsv, kFollow, kIdentify };
const char* to_string(MissionType type);

struct MissionSettings {
  MissionType type = MissionType::kHover;
  double duration_s = 30.0;  // how long a simulated flight (or the daemon's mission) lasts

  Target hover{0, 0, 1.5, 0};

  Target ramp_start{0, 0, 1.5, 0};
  Target ramp_velocity{0.2, 0, 0, 0};  // eq. (9): 0.2 m/s along x

  double square_side_m = 1.5;
  double square_speed_mps = 0.2;
  double square_altitude_m = 1.5;
  double square_x0 = 0, square_y0 = 0;  // first corner
  double square_yaw_rad = 0;
  bool square_clockwise = false;
  int square_laps = 1;  // 0: without end

  std::vector<Target> waypoints{{0, 0, 1.5, 0}};
  double waypoints_speed_mps = 0.2;
  bool waypoints_loop = false;

  std::string csv_file;  // resolved against the config file's folder

  FollowSettings follow;  // `<prefix>.follow.*` and the geofence

  IdentifySettings identify;  // `<prefix>.identify.*` and the geofence

  // Reads every key of `<prefix>` (all mission types, so that a typo in any of
  // them is caught); throws config::ConfigError naming the key.
  static MissionSettings from_config(const config::Config& config,
                                     const std::string& prefix = "mission");
};

// Builds the reference of `settings.type`. Throws config::ConfigError (key
// under `prefix`) if it cannot, e.g. an unreadable CSV file.
std::unique_ptr<Reference> make_reference(const MissionSettings& settings,
                                          const std::string& prefix = "mission");

}  // namespace quadtrack::control
