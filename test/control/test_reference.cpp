#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <sstream>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/constant_velocity_reference.hpp"
#include "quadtrack/control/csv_reference.hpp"
#include "quadtrack/control/mission.hpp"
#include "quadtrack/control/path_reference.hpp"

using namespace quadtrack;
using namespace quadtrack::control;

TEST_CASE("ramp follows eq. (9) and hover stays put") {
  const ConstantVelocityReference ramp(Target(0, 0, 1.5, 0), Target(0.2, 0, 0, 0));
  const auto s = ramp.sample(10.0);
  CHECK(s.w(0) == Approx(2.0));
  CHECK(s.w(2) == 1.5);
  CHECK(s.w_dot(0) == 0.2);
  CHECK(s.segment == 0);
  CHECK(ramp.sample(-1.0).w(0) == 0.0);
  CHECK(std::string(ramp.name()) == "ramp");
  const auto hover = ConstantVelocityReference::hover(Target(1, 2, 3, 0.5));
  CHECK(hover.sample(100.0).w == Target(1, 2, 3, 0.5));
  CHECK(hover.sample(100.0).w_dot.isZero());
}

TEST_CASE("the paper's square: a = 1.5 m at 0.2 m/s - one segment per side") {
  const auto sq = PathReference::square(1.5, 0.2, 1.5, 0, 0, 0, false, 2);
  CHECK(sq.legs_per_lap() == 4);
  CHECK(sq.lap_duration_s() == Approx(30.0));
  CHECK(sq.duration_s() == Approx(60.0));
  auto s = sq.sample(3.75);  // half the first side
  CHECK(s.w(0) == Approx(0.75));
  CHECK(s.w(1) == Approx(0.0));
  CHECK(s.w(2) == 1.5);
  CHECK(s.w_dot(0) == Approx(0.2));
  CHECK(s.segment == 0);
  s = sq.sample(7.5 + 3.75);  // second side goes +y (counter-clockwise)
  CHECK(s.w(0) == Approx(1.5));
  CHECK(s.w(1) == Approx(0.75));
  CHECK(s.w_dot(1) == Approx(0.2));
  CHECK(s.segment == 1);
  s = sq.sample(30.0 + 22.5 + 1.0);  // second lap, fourth side, back along -y
  CHECK(s.segment == 7);
  CHECK(s.w(0) == Approx(0.0));
  CHECK(s.w(1) == Approx(1.5 - 0.2));
  CHECK(s.w_dot(1) == Approx(-0.2));
  s = sq.sample(61.0);
  CHECK(s.finished);
  CHECK(s.segment == 8);
  CHECK(s.w.head<3>().isApprox(Eigen::Vector3d(0, 0, 1.5)));
  CHECK(s.w_dot.isZero());
  const auto cw = PathReference::square(1.5, 0.2, 1.5, 1, 1, 0, true, 1);
  CHECK(cw.sample(7.5 + 7.5).w(1) == Approx(1 - 1.5));
}

TEST_CASE("waypoints are flown at constant speed - yaw interpolated") {
  const PathReference path({Target(0, 0, 1, 0), Target(0, 0, 1, 0), Target(3, 4, 1, 1.0)}, 1.0,
                           false);
  CHECK(path.legs_per_lap() == 1);  // the repeated point is dropped
  const auto s = path.sample(2.5);
  CHECK(s.w(0) == Approx(1.5));
  CHECK(s.w(1) == Approx(2.0));
  CHECK(s.w(3) == Approx(0.5));
  CHECK(s.w_dot.head<3>().norm() == Approx(1.0));
  CHECK(path.sample(5.0).finished);
  CHECK_THROWS_AS(PathReference({Target::Zero()}, 0.0, false), std::invalid_argument);
  CHECK_THROWS_AS(PathReference({Target::Zero()}, 1.0, false, 0), std::invalid_argument);
  const PathReference single({Target(1, 1, 1, 0)}, 1.0, false);
  CHECK(single.sample(3.0).w == Target(1, 1, 1, 0));
}

TEST_CASE("a waypoint path that climbs: 3-D legs at the path speed (issue 25)") {
  // A vertical leg (1 m straight up), then a climbing one (1 m along x and 1 m up).
  const double speed = 0.5;
  const PathReference path({Target(0, 0, 1, 0), Target(0, 0, 2, 0), Target(1, 0, 3, 0)}, speed,
                           false);
  const double length = 1.0 + std::sqrt(2.0);  // m, the 3-D length
  CHECK(path.legs_per_lap() == 2);             // the vertical leg is not dropped
  CHECK(path.duration_s() == Approx(length / speed));
  // Half way up the vertical leg: climbing at the speed, not stepping.
  auto s = path.sample(1.0);
  CHECK(s.w(2) == Approx(1.5));
  CHECK(s.w_dot(2) == Approx(speed));
  CHECK(s.w_dot.head<3>().norm() == Approx(speed));
  CHECK(s.segment == 0);
  // On the climbing leg: |dw/dt| is the speed, not sqrt(2) times it.
  s = path.sample(1.0 / speed + 1.0);  // 1 s into the second leg
  CHECK(s.segment == 1);
  CHECK(s.w_dot.head<3>().norm() == Approx(speed));
  CHECK(s.w_dot(0) == Approx(speed / std::sqrt(2.0)));
  CHECK(s.w_dot(2) == Approx(speed / std::sqrt(2.0)));
  // The samples themselves move at the speed (a finite difference every 20 ms,
  // away from the corner): no step in altitude anywhere along the path.
  const double h = 0.02;
  double fastest = 0, slowest = 1e9;
  for (double t = 0.01; t + h < path.duration_s(); t += h) {
    if (std::abs(t - 1.0 / speed) < h) continue;  // the corner
    const double v = (path.sample(t + h).w - path.sample(t).w).head<3>().norm() / h;
    fastest = std::max(fastest, v);
    slowest = std::min(slowest, v);
  }
  CHECK(fastest == Approx(speed).epsilon(1e-6));
  CHECK(slowest == Approx(speed).epsilon(1e-6));
  CHECK(path.sample(length / speed + 0.01).finished);
  CHECK_FALSE(path.sample(length / speed - 0.01).finished);
}

TEST_CASE("the square's direction: ccw turns left - cw turns right - both start along +x") {
  for (const bool clockwise : {false, true}) {
    INFO((clockwise ? "cw" : "ccw"));
    const auto sq = PathReference::square(2.0, 0.5, 1.0, 0, 0, 0, clockwise, 1);
    const auto first = sq.sample(1.0).w_dot;   // first side
    const auto second = sq.sample(5.0).w_dot;  // second side
    CHECK(first(0) == Approx(0.5));
    CHECK(first(1) == Approx(0.0).margin(1e-12));
    // The turn's sign: the z of first x second (positive: a left turn).
    const double turn = first(0) * second(1) - first(1) * second(0);
    CHECK((clockwise ? turn < 0 : turn > 0));
    // The far corner: (2, 2) counter-clockwise, (2, -2) clockwise.
    CHECK(sq.sample(8.0).w(1) == Approx(clockwise ? -2.0 : 2.0));
  }
}

TEST_CASE("a CSV trajectory is interpolated - with its slope as derivative") {
  std::istringstream text("t,x,y,z,psi\n0,0,0,1,0\n1,1,0,1,0\n3, 1, 2, 1, 0.5\n");
  const auto csv = CsvReference::parse(text);
  auto s = csv.sample(0.5);
  CHECK(s.w(0) == Approx(0.5));
  CHECK(s.w_dot(0) == Approx(1.0));
  s = csv.sample(2.0);
  CHECK(s.w(1) == Approx(1.0));
  CHECK(s.w(3) == Approx(0.25));
  CHECK(s.w_dot(1) == Approx(1.0));
  CHECK_FALSE(s.finished);
  s = csv.sample(5.0);
  CHECK(s.finished);
  CHECK(s.w(1) == 2.0);
  CHECK(s.w_dot.isZero());
  std::istringstream bad_order("0,0,0,1,0\n0,1,0,1,0\n");
  CHECK_THROWS_WITH(CsvReference::parse(bad_order), Catch::Contains("increase"));
  std::istringstream bad_text("t,x,y,z,psi\n0,0,0,1,0\n1,x,0,1,0\n");
  CHECK_THROWS_WITH(CsvReference::parse(bad_text), Catch::Contains("line 3"));
  std::istringstream short_row("0,0,0,1\n");
  CHECK_THROWS_WITH(CsvReference::parse(short_row), Catch::Contains("5 columns"));
}

TEST_CASE("missions are built from the mission section") {
  auto cfg = config::Config::from_string(R"(
mission:
  type: square
  duration_s: 40
  square: {side_m: 2.0, speed_mps: 0.5, laps: 0}
  waypoints:
    points: [[0, 0, 1], [1, 0, 1, 0.5]]
)");
  const auto s = MissionSettings::from_config(cfg, "mission");
  CHECK(cfg.unread_keys("mission").empty());
  CHECK(s.type == MissionType::kSquare);
  CHECK(s.duration_s == 40);
  CHECK(s.waypoints.size() == 2);
  CHECK(s.waypoints[1](3) == 0.5);
  const auto ref = make_reference(s, "mission");
  CHECK(ref->sample(4.0 + 2.0).w(1) == Approx(1.0));  // second side, endless
  CHECK(ref->sample(1000.0).segment == 250);

  cfg.set("mission.type", "spiral");
  CHECK_THROWS_WITH(MissionSettings::from_config(cfg, "mission"), Catch::Contains("mission.type"));
  cfg.set("mission.type", "waypoints");
  cfg.set("mission.waypoints.points", "[[0, 0], [1, 0, 1]]");
  CHECK_THROWS_WITH(MissionSettings::from_config(cfg, "mission"),
                    Catch::Contains("mission.waypoints.points[0]"));
  cfg.set("mission.waypoints.points", "[[0, 0, 1], [1, 0, 1]]");
  cfg.set("mission.type", "csv");
  CHECK_THROWS_WITH(MissionSettings::from_config(cfg, "mission"),
                    Catch::Contains("mission.csv.file"));
  cfg.set("mission.csv.file", "/nonexistent/trajectory.csv");
  const auto csv_settings = MissionSettings::from_config(cfg, "mission");
  CHECK_THROWS_WITH(make_reference(csv_settings, "mission"), Catch::Contains("mission.csv.file"));
}

TEST_CASE("a CSV mission file is found next to the config file") {
  const std::string dir = QUADTRACK_BINARY_DIR;
  {
    std::ofstream(dir + "/test_mission_traj.csv") << "t,x,y,z,psi\n0,0,0,1,0\n10,2,0,1,0\n";
    std::ofstream(dir + "/test_mission.yaml")
        << "mission: {type: csv, csv: {file: test_mission_traj.csv}}\n";
  }
  const auto cfg = config::Config::from_file(dir + "/test_mission.yaml");
  const auto ref = make_reference(MissionSettings::from_config(cfg, "mission"), "mission");
  CHECK(ref->sample(5.0).w(0) == Approx(1.0));
}
