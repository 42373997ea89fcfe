#include "quadtrack/control/mission.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/constant_velocity_reference.hpp"
#include "quadtrack/control/csv_reference.hpp"
#include "quadtrack/control/path_reference.hpp"

namespace quadtrack::control {
namespace {

constexpr double kMaxCoordinate = 1000.0;  // m
constexpr double kMaxSpeed = 10.0;         // m/s
constexpr double kPi = std::numbers::pi;

Target read_point(const config::Config& c, const std::string& key, const Target& d) {
  const auto v = c.get_doubles(key, {d(0), d(1), d(2)}, -kMaxCoordinate, kMaxCoordinate);
  return {v[0], v[1], v[2], 0.0};
}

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
  const MissionSettings d;
  MissionSettings s;
  const std::string type = c.get_enum(prefix + ".type", to_string(d.type),
                                      {"hover", "ramp", "square", "waypoints", "csv", "follow", "identify"});
  for (auto t : {MissionType::kHover, MissionType::kRamp, MissionType::kSquare,
                 MissionType::kWaypoints, MissionType::kCsv, MissionType::kFollow,
                 MissionType::kIdentify}) {
    if (type == to_string(t)) s.type = t;
  }
  s.duration_s = c.get_double(prefix + ".duration_s", d.duration_s, 0.01, 86400);

  s.hover = read_point(c, prefix + ".hover.position", d.hover);
  s.hover(3) = c.get_double(prefix + ".hover.yaw_rad", d.hover(3), -kPi, kPi);

  s.ramp_start = read_point(c, prefix + ".ramp.start", d.ramp_start);
  s.ramp_start(3) = c.get_double(prefix + ".ramp.yaw_rad", d.ramp_start(3), -kPi, kPi);
  const auto v = c.get_doubles(prefix + ".ramp.velocity",
                               {d.ramp_velocity(0), d.ramp_velocity(1), d.ramp_velocity(2)},
                               -kMaxSpeed, kMaxSpeed);
  s.ramp_velocity = Target(v[0], v[1], v[2], 0.0);

  s.square_side_m = c.get_double(prefix + ".square.side_m", d.square_side_m, 0.01, 100);
  s.square_speed_mps =
      c.get_double(prefix + ".square.speed_mps", d.square_speed_mps, 0.001, kMaxSpeed);
  s.square_altitude_m =
      c.get_double(prefix + ".square.altitude_m", d.square_altitude_m, -kMaxCoordinate, 100);
  const auto corner = c.get_doubles(prefix + ".square.origin", {d.square_x0, d.square_y0},
                                    -kMaxCoordinate, kMaxCoordinate);
  s.square_x0 = corner[0];
  s.square_y0 = corner[1];
  s.square_yaw_rad = c.get_double(prefix + ".square.yaw_rad", d.square_yaw_rad, -kPi, kPi);
  s.square_clockwise =
      c.get_enum(prefix + ".square.direction", "ccw", {"ccw", "cw"}) == std::string("cw");
  s.square_laps = c.get_int(prefix + ".square.laps", d.square_laps, 0, 1000);

  s.waypoints = read_waypoints(c, prefix + ".waypoints.points", d.waypoints);
  s.waypoints_speed_mps =
      c.get_double(prefix + ".waypoints.speed_mps", d.waypoints_speed_mps, 0.001, kMaxSpeed);
  s.waypoints_loop = c.get_bool(prefix + ".waypoints.loop", d.waypoints_loop);

  s.csv_file = c.get_path(prefix + ".csv.file", d.csv_file);
  if (s.type == MissionType::kCsv && s.csv_file.empty())
    throw config::ConfigError(prefix + ".csv.file", "required when " + prefix + ".type is csv");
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
