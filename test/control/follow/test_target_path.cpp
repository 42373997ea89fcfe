// The simulator's target bodies (sim/flight/target_path.hpp): bounded, seeded, and
// faults only on what is observed.
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "quadtrack/config/config.hpp"
#include "quadtrack/sim/flight/target_path.hpp"

using namespace quadtrack;
using namespace quadtrack::sim;

namespace {

struct Bounds {
  double max_speed = 0, max_accel = 0;
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  double distance = 0;
  int turns_while_moving = 0;  // ticks the heading changed at speed (a ground robot must not)
};

Bounds fly(TargetPath& path, double duration_s, double dt = 0.01) {
  Bounds b;
  control::Target v_prev = path.truth().velocity;
  control::Target p_prev = path.truth().pose;
  for (double t = dt; t <= duration_s; t += dt) {
    const TargetTruth& x = path.advance(t);
    b.max_speed = std::max(b.max_speed, x.velocity.head<2>().norm());
    b.max_accel = std::max(b.max_accel, (x.velocity - v_prev).head<2>().norm() / dt);
    b.min_x = std::min(b.min_x, x.pose(0));
    b.max_x = std::max(b.max_x, x.pose(0));
    b.min_y = std::min(b.min_y, x.pose(1));
    b.max_y = std::max(b.max_y, x.pose(1));
    b.distance += (x.pose - p_prev).head<2>().norm();
    if (std::abs(x.pose(3) - p_prev(3)) > 1e-9 && x.velocity.head<2>().norm() > 1e-9 &&
        (x.pose - p_prev).head<2>().norm() > 1e-9 && std::abs(x.velocity(3)) > 1e-9)
      ++b.turns_while_moving;
    v_prev = x.velocity;
    p_prev = x.pose;
  }
  return b;
}

TargetPathSettings settings(TargetPathType type, double speed) {
  TargetPathSettings s;
  s.enabled = true;
  s.path = type;
  s.speed_mps = speed;
  s.max_accel_mps2 = 0.5;
  return s;
}

}  // namespace

TEST_CASE("target path - a random walk keeps its speed - acceleration and area bounds") {
  for (const double speed : {0.2, 0.5}) {
    TargetPath path(settings(TargetPathType::kRandomWalk, speed));
    const Bounds b = fly(path, 300);
    INFO("speed " << speed << " max " << b.max_speed << " accel " << b.max_accel);
    CHECK(b.max_speed <= speed + 1e-9);
    CHECK(b.max_accel <= 0.5 + 1e-6);
    CHECK(b.min_x >= -2.0);
    CHECK(b.max_x <= 2.0);
    CHECK(b.min_y >= -2.0);
    CHECK(b.max_y <= 2.0);
    // It roams: most of the area's width in both axes, at most of its speed.
    CHECK(b.max_x - b.min_x > 2.5);
    CHECK(b.max_y - b.min_y > 2.5);
    CHECK(b.distance > 0.7 * speed * 300);
  }
}

TEST_CASE("target path - a seed gives one path - another seed another") {
  auto s = settings(TargetPathType::kRandomWalk, 0.3);
  TargetPath a(s), b(s);
  s.seed = 2;
  TargetPath c(s);
  fly(a, 30);
  fly(b, 30);
  fly(c, 30);
  CHECK(a.truth().pose == b.truth().pose);
  CHECK((a.truth().pose - c.truth().pose).head<2>().norm() > 0.05);
  // Observation noise draws from its own generator: the path stays the same.
  s.seed = 1;
  s.position_noise_m = 0.01;
  TargetPath noisy(s);
  fly(noisy, 30);
  CHECK(noisy.truth().pose == a.truth().pose);
  const auto seen = noisy.observe();
  REQUIRE(seen.has_value());
  CHECK(*seen != noisy.truth().pose);
  CHECK((*seen - noisy.truth().pose).norm() < 0.1);
}

TEST_CASE("target path - a ground robot drives straight and turns only on the spot") {
  for (const double speed : {0.2, 0.5}) {
    TargetPath path(settings(TargetPathType::kGroundRobot, speed));
    const Bounds b = fly(path, 300);
    INFO("speed " << speed);
    CHECK(b.max_speed <= speed + 1e-9);
    CHECK(b.max_accel <= 0.5 + 1e-6);
    CHECK(b.turns_while_moving == 0);
    CHECK(b.min_x >= -2.0);
    CHECK(b.max_x <= 2.0);
    CHECK(b.min_y >= -2.0);
    CHECK(b.max_y <= 2.0);
    CHECK(b.distance > 0.4 * speed * 300);  // it stops to turn now and then
  }
}

TEST_CASE("target path - the square and a CSV path") {
  auto s = settings(TargetPathType::kSquare, 0.25);
  s.square_side_m = 1.0;
  s.start = {0.5, -0.5};
  s.height_m = 0.3;
  TargetPath square(s);
  CHECK(square.advance(2.0).pose.head<3>().isApprox(Eigen::Vector3d(1.0, -0.5, 0.3)));
  CHECK(square.advance(6.0).pose.head<3>().isApprox(Eigen::Vector3d(1.5, 0.0, 0.3)));
  CHECK(square.truth().pose(3) == Approx(M_PI / 2));  // heading along the second side
  CHECK(square.truth().velocity.head<2>().isApprox(Eigen::Vector2d(0, 0.25)));
  CHECK(square.advance(16.0 + 2.0).pose.head<3>().isApprox(Eigen::Vector3d(1.0, -0.5, 0.3)));

  const auto dir = std::filesystem::temp_directory_path() / "quadtrack-target-path-test";
  std::filesystem::create_directories(dir);
  const auto file = dir / "path.csv";
  std::ofstream(file) << "t,x,y,z,psi\n0,0,0,0,0\n10,1,2,0,0.5\n";
  auto c = config::Config::from_string(
      "sim: {target: {enabled: true, path: csv, csv_file: " + file.string() + "}}");
  TargetPath csv(TargetPathSettings::from_config(c, "sim.target"));
  CHECK(csv.advance(5.0).pose.isApprox(control::Target(0.5, 1.0, 0.0, 0.25)));
  CHECK(csv.truth().velocity.head<2>().isApprox(Eigen::Vector2d(0.1, 0.2)));
  std::filesystem::remove_all(dir);

  c.set("sim.target.csv_file", "/nonexistent/path.csv");
  CHECK_THROWS_WITH(TargetPath(TargetPathSettings::from_config(c, "sim.target")),
                    Catch::StartsWith("sim.target.csv_file"));
}

TEST_CASE("target path - blackout and jump change what is observed - not the truth") {
  auto s = settings(TargetPathType::kSquare, 0.2);
  s.blackout = {2.0, 1.0};
  s.jump = {5.0, 100.0};
  s.jump_offset_m = {2.0, 0.0, 0.0};
  TargetPath path(s);
  path.advance(1.0);
  REQUIRE(path.observe().has_value());
  CHECK(*path.observe() == path.truth().pose);
  path.advance(2.5);
  CHECK_FALSE(path.observe().has_value());
  path.advance(3.5);
  CHECK(path.observe().has_value());
  path.advance(6.0);
  const auto seen = path.observe();
  REQUIRE(seen.has_value());
  CHECK((*seen - path.truth().pose).head<3>().isApprox(Eigen::Vector3d(2, 0, 0)));
}

TEST_CASE("target path - settings from config name the bad key") {
  auto c = config::Config::from_string(
      "sim: {target: {enabled: true, path: ground_robot, speed_mps: 0.5, seed: 9,"
      " area_min_m: [-1, -1], area_max_m: [1, 1], jump: {at_s: 3, duration_s: 1,"
      " offset_m: [0, 2, 0]}}}");
  const auto s = TargetPathSettings::from_config(c, "sim.target");
  CHECK(s.path == TargetPathType::kGroundRobot);
  CHECK(s.speed_mps == 0.5);
  CHECK(s.seed == 9);
  CHECK(s.jump.at_s == 3);
  CHECK(s.jump_offset_m[1] == 2);
  CHECK_NOTHROW(c.reject_unknown({"sim.target"}));
  c.set("sim.target.start", "[5, 0]");
  CHECK_THROWS_WITH(TargetPathSettings::from_config(c, "sim.target"),
                    Catch::StartsWith("sim.target.start"));
  c.set("sim.target.start", "[0, 0]");
  c.set("sim.target.path", "spiral");
  CHECK_THROWS_WITH(TargetPathSettings::from_config(c, "sim.target"),
                    Catch::StartsWith("sim.target.path"));
}

TEST_CASE("target path - default.yaml documents every sim.target key with the built-in default") {
  const auto c = config::Config::from_file(QUADTRACK_SOURCE_DIR "/config/default.yaml");
  const auto s = TargetPathSettings::from_config(c, "sim.target");
  const TargetPathSettings d;
  CHECK(s.enabled == d.enabled);
  CHECK(s.tracker == d.tracker);
  CHECK(s.path == d.path);
  CHECK(s.speed_mps == d.speed_mps);
  CHECK(s.max_accel_mps2 == d.max_accel_mps2);
  CHECK(s.seed == d.seed);
  CHECK(s.start == d.start);
  CHECK(s.height_m == d.height_m);
  CHECK(s.yaw_rad == d.yaw_rad);
  CHECK(s.area_min == d.area_min);
  CHECK(s.area_max == d.area_max);
  CHECK(s.square_side_m == d.square_side_m);
  CHECK(s.csv_file == d.csv_file);
  CHECK(s.change_s == d.change_s);
  CHECK(s.turn_rate_rad_s == d.turn_rate_rad_s);
  CHECK(s.mean_straight_s == d.mean_straight_s);
  CHECK(s.position_noise_m == d.position_noise_m);
  CHECK(s.blackout.at_s == d.blackout.at_s);
  CHECK(s.jump.at_s == d.jump.at_s);
  CHECK(s.jump_offset_m == d.jump_offset_m);
  CHECK(c.has("sim.target.jump.offset_m"));
  CHECK_NOTHROW(c.reject_unknown({"sim.target"}));
}
