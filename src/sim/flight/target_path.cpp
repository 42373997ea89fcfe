#include "quadtrack/sim/flight/target_path.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "quadtrack/config/schema.hpp"
#include "quadtrack/control/csv_reference.hpp"
#include "quadtrack/control/path_reference.hpp"
#include "quadtrack/estimation/angle.hpp"
#include "quadtrack/sim/flight/target_path_schema.hpp"

namespace quadtrack::sim {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kMaxStepS = 0.005;
constexpr double kEdgeMarginM = 0.15;  // kept between a roaming target and the area's edge

}  // namespace

const char* to_string(TargetPathType type) {
  switch (type) {
    case TargetPathType::kSquare:
      return "square";
    case TargetPathType::kRandomWalk:
      return "random_walk";
    case TargetPathType::kCsv:
      return "csv";
    case TargetPathType::kGroundRobot:
      return "ground_robot";
  }
  return "?";
}

TargetPathSettings TargetPathSettings::from_config(const config::Config& c,
                                                   const std::string& prefix) {
  const config::SchemaReader r(c, kTargetPathSchema, prefix);
  TargetPathSettings s;
  s.enabled = r.flag("enabled");
  s.tracker = r.text("tracker");
  if (s.tracker.empty()) throw config::ConfigError(r.key("tracker"), "must not be empty");
  const std::string path = r.choice("path");
  for (auto t : {TargetPathType::kSquare, TargetPathType::kRandomWalk, TargetPathType::kCsv,
                 TargetPathType::kGroundRobot})
    if (path == to_string(t)) s.path = t;
  s.speed_mps = r.number("speed_mps");
  s.max_accel_mps2 = r.number("max_accel_mps2");
  s.seed = static_cast<std::uint64_t>(r.integer("seed"));
  s.start = r.list<2>("start");
  s.height_m = r.number("height_m");
  s.yaw_rad = r.number("yaw_rad");
  s.area_min = r.list<2>("area_min_m");
  s.area_max = r.list<2>("area_max_m");
  for (int i = 0; i < 2; ++i) {
    const auto k = static_cast<std::size_t>(i);
    if (!(s.area_max[k] - s.area_min[k] > 4 * kEdgeMarginM))
      throw config::ConfigError(r.key("area_max_m"),
                                "must be more than 0.6 m above area_min_m on each axis");
    if (s.path == TargetPathType::kRandomWalk || s.path == TargetPathType::kGroundRobot) {
      if (!(s.start[k] >= s.area_min[k] && s.start[k] <= s.area_max[k]))
        throw config::ConfigError(r.key("start"),
                                  "must be inside the area (area_min_m, "
                                  "area_max_m)");
    }
  }
  s.square_side_m = r.number("square_side_m");
  s.csv_file = r.path("csv_file");
  if (s.enabled && s.path == TargetPathType::kCsv && s.csv_file.empty())
    throw config::ConfigError(r.key("csv_file"), "required when " + r.key("path") + " is csv");
  s.change_s = r.number("change_s");
  s.turn_rate_rad_s = r.number("turn_rate_rad_s");
  s.mean_straight_s = r.number("mean_straight_s");
  s.position_noise_m = r.number("position_noise_m");
  s.blackout = FaultWindow::from_config(c, prefix + ".blackout");
  s.jump = FaultWindow::from_config(c, prefix + ".jump");
  s.jump_offset_m = r.list<3>("jump.offset_m");
  return s;
}

TargetPath::TargetPath(const TargetPathSettings& settings)
    : settings_(settings), rng_(settings.seed), noise_rng_(settings.seed ^ 0x9e3779b97f4a7c15ULL) {
  switch (settings_.path) {
    case TargetPathType::kSquare:
      planned_ = std::make_unique<control::PathReference>(control::PathReference::square(
          settings_.square_side_m, settings_.speed_mps, settings_.height_m, settings_.start[0],
          settings_.start[1], 0.0, false, 0));
      break;
    case TargetPathType::kCsv:
      try {
        planned_ = std::make_unique<control::CsvReference>(
            control::CsvReference::load(settings_.csv_file));
      } catch (const std::invalid_argument& e) {
        throw config::ConfigError("sim.target.csv_file", e.what());
      }
      break;
    case TargetPathType::kRandomWalk:
    case TargetPathType::kGroundRobot:
      break;
  }
  truth_.pose << settings_.start[0], settings_.start[1], settings_.height_m, settings_.yaw_rad;
  if (planned_) {
    const control::ReferenceSample s = planned_->sample(0.0);
    truth_.pose = s.w;
    if (settings_.path == TargetPathType::kSquare) truth_.pose(3) = 0.0;  // heading along +x
  }
  next_change_s_ = 0.0;
  next_turn_s_ = exponential(settings_.mean_straight_s);
}

TargetPath::~TargetPath() = default;

double TargetPath::exponential(double mean) {
  return -mean * std::log(1.0 - uniform_(rng_) * (1.0 - 1e-12));
}

bool TargetPath::heading_out(double stop_m) const {
  const double ahead = stop_m + kEdgeMarginM;
  const double x = truth_.pose(0) + ahead * std::cos(truth_.pose(3));
  const double y = truth_.pose(1) + ahead * std::sin(truth_.pose(3));
  return x < settings_.area_min[0] || x > settings_.area_max[0] || y < settings_.area_min[1] ||
         y > settings_.area_max[1];
}

const TargetTruth& TargetPath::advance(double t_s) {
  if (planned_) {
    if (t_s > t_) t_ = t_s;
    const control::ReferenceSample s = planned_->sample(t_);
    const double previous = truth_.pose(3);
    truth_.pose.head<3>() = s.w.head<3>();
    truth_.velocity = s.w_dot;
    if (settings_.path == TargetPathType::kSquare) {
      // Heading along the side (it turns on the spot at each corner).
      const double heading = std::atan2(s.w_dot(1), s.w_dot(0));
      truth_.pose(3) = previous + estimation::wrap_angle(heading - previous);
      truth_.velocity(3) = 0.0;
    } else {
      truth_.pose(3) = s.w(3);
    }
    return truth_;
  }
  while (t_ < t_s) {
    const double h = std::min(kMaxStepS, t_s - t_);
    step(h);
    t_ += h;
  }
  return truth_;
}

void TargetPath::step(double h) {
  if (settings_.path == TargetPathType::kRandomWalk) {
    step_random_walk(h);
  } else {
    step_ground_robot(h);
  }
}

void TargetPath::step_random_walk(double h) {
  const double a_max = settings_.max_accel_mps2;
  if (t_ >= next_change_s_) {
    const double angle = 2.0 * kPi * uniform_(rng_);
    const double magnitude = a_max * std::sqrt(uniform_(rng_));  // uniform over the disc
    accel_ = {magnitude * std::cos(angle), magnitude * std::sin(angle)};
    next_change_s_ = t_ + exponential(settings_.change_s);
  }
  double vx = truth_.velocity(0), vy = truth_.velocity(1);
  double ax = accel_[0], ay = accel_[1];
  // Heading for the edge (its stopping point ahead is outside): steer back
  // toward the centre at full acceleration.
  const double speed = std::hypot(vx, vy);
  const double stop_m = speed * speed / (2.0 * a_max);
  const double px = truth_.pose(0) + (speed > 1e-9 ? vx / speed * (stop_m + kEdgeMarginM) : 0.0);
  const double py = truth_.pose(1) + (speed > 1e-9 ? vy / speed * (stop_m + kEdgeMarginM) : 0.0);
  if (px < settings_.area_min[0] || px > settings_.area_max[0] || py < settings_.area_min[1] ||
      py > settings_.area_max[1]) {
    const double cx = 0.5 * (settings_.area_min[0] + settings_.area_max[0]) - truth_.pose(0);
    const double cy = 0.5 * (settings_.area_min[1] + settings_.area_max[1]) - truth_.pose(1);
    const double n = std::hypot(cx, cy);
    if (n > 1e-9) {
      ax = a_max * cx / n;
      ay = a_max * cy / n;
    }
  }
  vx += ax * h;
  vy += ay * h;
  const double v = std::hypot(vx, vy);
  if (v > settings_.speed_mps) {
    vx *= settings_.speed_mps / v;
    vy *= settings_.speed_mps / v;
  }
  truth_.pose(0) =
      std::clamp(truth_.pose(0) + vx * h, settings_.area_min[0], settings_.area_max[0]);
  truth_.pose(1) =
      std::clamp(truth_.pose(1) + vy * h, settings_.area_min[1], settings_.area_max[1]);
  const double previous = truth_.pose(3);
  if (std::hypot(vx, vy) > 0.02)
    truth_.pose(3) = previous + estimation::wrap_angle(std::atan2(vy, vx) - previous);
  truth_.velocity << vx, vy, 0.0, (truth_.pose(3) - previous) / h;
}

void TargetPath::step_ground_robot(double h) {
  const double a_max = settings_.max_accel_mps2;
  double yaw_rate = 0.0;
  switch (robot_) {
    case Robot::kDriving: {
      speed_ = std::min(speed_ + a_max * h, settings_.speed_mps);
      const bool edge = heading_out(speed_ * speed_ / (2.0 * a_max));
      if (edge || t_ >= next_turn_s_) {
        robot_ = Robot::kBraking;
        returning_ = edge;
      }
      break;
    }
    case Robot::kBraking:
      speed_ = std::max(speed_ - a_max * h, 0.0);
      if (speed_ == 0.0) {
        if (returning_) {
          const double cx = 0.5 * (settings_.area_min[0] + settings_.area_max[0]) - truth_.pose(0);
          const double cy = 0.5 * (settings_.area_min[1] + settings_.area_max[1]) - truth_.pose(1);
          turn_left_rad_ = estimation::wrap_angle(std::atan2(cy, cx) - truth_.pose(3)) +
                           (uniform_(rng_) - 0.5) * 0.5 * kPi;
        } else {
          const double sign = uniform_(rng_) < 0.5 ? -1.0 : 1.0;
          turn_left_rad_ = sign * (0.25 * kPi + 0.75 * kPi * uniform_(rng_));
        }
        robot_ = Robot::kTurning;
      }
      break;
    case Robot::kTurning: {
      const double turn =
          std::clamp(turn_left_rad_, -settings_.turn_rate_rad_s * h, settings_.turn_rate_rad_s * h);
      truth_.pose(3) += turn;
      turn_left_rad_ -= turn;
      yaw_rate = turn / h;
      if (std::abs(turn_left_rad_) < 1e-9) {
        robot_ = Robot::kDriving;
        next_turn_s_ = t_ + exponential(settings_.mean_straight_s);
      }
      break;
    }
  }
  const double vx = speed_ * std::cos(truth_.pose(3)), vy = speed_ * std::sin(truth_.pose(3));
  truth_.pose(0) =
      std::clamp(truth_.pose(0) + vx * h, settings_.area_min[0], settings_.area_max[0]);
  truth_.pose(1) =
      std::clamp(truth_.pose(1) + vy * h, settings_.area_min[1], settings_.area_max[1]);
  truth_.velocity << vx, vy, 0.0, yaw_rate;
}

std::optional<control::Target> TargetPath::observe() {
  if (settings_.blackout.active(t_)) return std::nullopt;
  control::Target pose = truth_.pose;
  if (settings_.position_noise_m > 0) {
    for (int i = 0; i < 3; ++i) pose(i) += settings_.position_noise_m * normal_(noise_rng_);
  }
  if (settings_.jump.active(t_)) {
    for (int i = 0; i < 3; ++i) pose(i) += settings_.jump_offset_m[static_cast<std::size_t>(i)];
  }
  return pose;
}

}  // namespace quadtrack::sim
