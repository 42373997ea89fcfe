#include "quadtrack/control/mission.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/control/constant_velocity_reference.hpp"
#include "quadtrack/control/csv_reference.hpp"
#include "quadtrack/control/mission_schema.hpp"
#include "quadtrack/control/path_reference.hpp"

namespace quadtrack::control {
namespace {

constexpr double kMaxCoordinate = kMaxCoordinateM;

std::vector<Target> read_waypoints(const config::Config& c, const std::string& key,
                                   const std::vector<Target>& d) {
  const YAML::Node node = c.node(key);
  if (!node.IsDefined() || node.IsNull()) return d;
  if (!node.IsSequence() || node.size() == 0)
    throw config::ConfigError(key, "expected a list of [x, y, z] or [x, y, z, psi] points");
  std::vector<Target> points;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node p = node[i];
    const std::string where = key + "[" + std::to_string(i) + "]";
    if (!p.IsSequence() || (p.size() != 3 && p.size() != 4))
      throw config::ConfigError(where, "expected [x, y, z] or [x, y, z, psi]");
    Target t = Target::Zero();
    for (std::size_t j = 0; j < p.size(); ++j) {
      try {
        t(static_cast<int>(j)) = p[j].as<double>();
      } catch (const YAML::Exception&) {
        throw config::ConfigError(where, "element " + std::to_string(j) + " is not a number");
      }
      if (!std::isfinite(t(static_cast<int>(j))) ||
          std::abs(t(static_cast<int>(j))) > kMaxCoordinate)
        throw config::ConfigError(where, "element " + std::to_string(j) + " out of range [-" +
                                             std::to_string(kMaxCoordinate) + ", " +
                                             std::to_string(kMaxCoordinate) + "]");
    }
    points.push_back(t);
  }
  return points;
}

}  // namespace

const char* to_string(MissionType type) {
  switch (type) {
    case MissionType::kHover:
      return "hover";
    case MissionType::kRamp:
      return "ramp";
    case MissionType::kSquare:
      return "square";
    case MissionType::kWaypoints:
      return "waypoints";
    case MissionType::kCsv:
      return "csv";
    case MissionType::kFollow:
      return "follow";
    case MissionType::kIdentify:
      return "identify";
  }
  return "?";
}

MissionSettings MissionSettings::from_config(const config::Config& c, const std::string& prefix) {
  const config::SchemaReader r(c, kMissionSchema, prefix);
  MissionSettings s;
  const std::string type = r.choice("type");
  for (auto t :
       {MissionType::kHover, MissionType::kRamp, MissionType::kSquare, MissionType::kWaypoints,
        MissionType::kCsv, MissionType::kFollow, MissionType::kIdentify}) {
    if (type == to_string(t)) s.type = t;
  }
  s.duration_s = r.number("duration_s");

  // In the order of the keys (the first bad one is the one named).
  const auto hover = r.list<3>("hover.position");
  s.hover = point(hover, r.number("hover.yaw_rad"));
  const auto ramp_start = r.list<3>("ramp.start");
  s.ramp_start = point(ramp_start, r.number("ramp.yaw_rad"));
  s.ramp_velocity = point(r.list<3>("ramp.velocity"), 0.0);

  s.square_side_m = r.number("square.side_m");
  s.square_speed_mps = r.number("square.speed_mps");
  s.square_altitude_m = r.number("square.altitude_m");
  const auto corner = r.list<2>("square.origin");
  s.square_x0 = corner[0];
  s.square_y0 = corner[1];
  s.square_yaw_rad = r.number("square.yaw_rad");
  s.square_clockwise = r.choice("square.direction") == "cw";
  s.square_laps = r.integer("square.laps");

  s.waypoints = read_waypoints(c, prefix + ".waypoints.points", s.waypoints);
  s.waypoints_speed_mps = r.number("waypoints.speed_mps");
  s.waypoints_loop = r.flag("waypoints.loop");

  s.csv_file = r.path("csv.file");
  if (s.type == MissionType::kCsv && s.csv_file.empty())
    throw config::ConfigError(r.key("csv.file"), "required when " + r.key("type") + " is csv");
  s.follow = FollowSettings::from_config(c, prefix + ".follow", s.type == MissionType::kFollow);
  s.identify =
      IdentifySettings::from_config(c, prefix + ".identify", s.type == MissionType::kIdentify);
  return s;
}

std::unique_ptr<Reference> make_reference(const MissionSettings& s, const std::string& prefix) {
  switch (s.type) {
    case MissionType::kHover:
      return std::make_unique<ConstantVelocityReference>(ConstantVelocityReference::hover(s.hover));
    case MissionType::kRamp:
      return std::make_unique<ConstantVelocityReference>(s.ramp_start, s.ramp_velocity);
    case MissionType::kSquare:
      return std::make_unique<PathReference>(PathReference::square(
          s.square_side_m, s.square_speed_mps, s.square_altitude_m, s.square_x0, s.square_y0,
          s.square_yaw_rad, s.square_clockwise, s.square_laps));
    case MissionType::kWaypoints:
      try {
        return std::make_unique<PathReference>(s.waypoints, s.waypoints_speed_mps, s.waypoints_loop,
                                               s.waypoints_loop ? 0 : 1);
      } catch (const std::invalid_argument& e) {
        throw config::ConfigError(prefix + ".waypoints", e.what());
      }
    case MissionType::kCsv:
      try {
        return std::make_unique<CsvReference>(CsvReference::load(s.csv_file));
      } catch (const std::invalid_argument& e) {
        throw config::ConfigError(prefix + ".csv.file", e.what());
      }
    case MissionType::kFollow:
      return std::make_unique<FollowReference>(s.follow);
    case MissionType::kIdentify:
      return std::make_unique<IdentifyReference>(s.identify);
  }
  throw config::ConfigError(prefix + ".type", "unknown mission type");
}

}  // namespace quadtrack::control
