// The `mission` config section and the reference it describes: hover, ramp
// (eq. 9), square (the paper's experiment), waypoints, a CSV trajectory, or
// follow (a live target: control/follow/follow_reference.hpp) or identify
// (an excitation flight for tools/quadtrack-identify: identify_reference.hpp).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "quadtrack/control/follow/follow_reference.hpp"
#include "quadtrack/control/identify_reference.hpp"
#include "quadtrack/control/mission_schema.hpp"
#include "quadtrack/control/reference/reference.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::control {

enum class MissionType { kHover, kRamp, kSquare, kWaypoints, kCsv, kFollow, kIdentify };
const char* to_string(MissionType type);

// x, y, z (m) and a yaw (rad) as a Target.
inline Target point(const std::array<double, 3>& p, double yaw_rad) {
  return {p[0], p[1], p[2], yaw_rad};
}

// Defaults and ranges: control/mission_schema.hpp.
struct MissionSettings {
  MissionType type = MissionType::kHover;
  // how long a simulated flight (or the daemon's mission) lasts
  double duration_s = kMissionSchema.number("duration_s");

  Target hover =
      point(kMissionSchema.list<3>("hover.position"), kMissionSchema.number("hover.yaw_rad"));

  Target ramp_start =
      point(kMissionSchema.list<3>("ramp.start"), kMissionSchema.number("ramp.yaw_rad"));
  Target ramp_velocity = point(kMissionSchema.list<3>("ramp.velocity"), 0);  // eq. (9)

  double square_side_m = kMissionSchema.number("square.side_m");
  double square_speed_mps = kMissionSchema.number("square.speed_mps");
  double square_altitude_m = kMissionSchema.number("square.altitude_m");
  double square_x0 = kMissionSchema.list<2>("square.origin")[0];  // first corner
  double square_y0 = kMissionSchema.list<2>("square.origin")[1];
  double square_yaw_rad = kMissionSchema.number("square.yaw_rad");
  bool square_clockwise = kMissionSchema.choice("square.direction") == "cw";
  int square_laps = kMissionSchema.integer("square.laps");  // 0: without end

  std::vector<Target> waypoints{{0, 0, 1.5, 0}};  // waypoints.points (not in the schema)
  double waypoints_speed_mps = kMissionSchema.number("waypoints.speed_mps");
  bool waypoints_loop = kMissionSchema.flag("waypoints.loop");

  // resolved against the config file's folder
  std::string csv_file{kMissionSchema.text("csv.file")};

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
