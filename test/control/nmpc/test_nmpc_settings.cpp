#include <catch2/catch.hpp>
#include <string>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/nmpc/nmpc_solver.hpp"

using namespace quadtrack;
using control::NmpcSettings;

TEST_CASE("NMPC defaults are the paper's weights and the issue's horizon") {
  const NmpcSettings s;
  CHECK(s.horizon_s == 1.0);
  CHECK(s.steps == 20);
  CHECK(s.gmres_iterations == 5);
  CHECK(s.q == std::array<double, 6>{1, 1, 8, 3, 1.5, 1.5});
  CHECK(s.r == std::array<double, 4>{1.5, 1.5, 3.0, 3.1});
  CHECK(s.jacobian == control::NmpcJacobian::kAnalytic);
  CHECK(s.model.velocity_gain == 1.458);
}

TEST_CASE("NMPC settings come from config - with the top-level model") {
  auto cfg = config::Config::from_string(R"(
control:
  nmpc:
    horizon_s: 2.0
    steps: 50
    gmres_iterations: 2
    q: [2, 2, 8, 3, 1, 1]
    jacobian: finite_difference
    feedforward_velocity: true
model:
  velocity_gain: 2.0
)");
  const auto s = NmpcSettings::from_config(cfg);
  CHECK(s.horizon_s == 2.0);
  CHECK(s.steps == 50);
  CHECK(s.gmres_iterations == 2);
  CHECK(s.q[0] == 2.0);
  CHECK(s.r == NmpcSettings{}.r);
  CHECK(s.jacobian == control::NmpcJacobian::kFiniteDifference);
  CHECK(s.model.velocity_gain == 2.0);
  // The controller's key is left for the controller to read.
  CHECK(cfg.unread_keys("control.nmpc") ==
        std::vector<std::string>{"control.nmpc.feedforward_velocity"});
}

TEST_CASE("the control.nmpc section of default.yaml matches the built-in defaults") {
  const auto cfg = config::Config::from_file(QUADTRACK_SOURCE_DIR "/config/default.yaml");
  const auto s = NmpcSettings::from_config(cfg);
  const NmpcSettings d;
  CHECK(s.horizon_s == d.horizon_s);
  CHECK(s.horizon_alpha == d.horizon_alpha);
  CHECK(s.steps == d.steps);
  CHECK(s.gmres_iterations == d.gmres_iterations);
  CHECK(s.zeta == d.zeta);
  CHECK(s.q == d.q);
  CHECK(s.r == d.r);
  CHECK(s.qf == d.qf);
  CHECK(s.dummy_weight == d.dummy_weight);
  CHECK(s.jacobian == d.jacobian);
  CHECK(s.fd_step == d.fd_step);
  CHECK(s.max_dt_s == d.max_dt_s);
  CHECK(s.init_tolerance == d.init_tolerance);
  CHECK(s.init_max_iterations == d.init_max_iterations);
  CHECK(s.init_gmres_iterations == d.init_gmres_iterations);
  CHECK(s.divergence_threshold == d.divergence_threshold);
  // Every key of the section is the solver's, except the controller's own.
  for (const auto& key : cfg.unread_keys("control.nmpc")) {
    INFO(key);
    CHECK((key == "control.nmpc.feedforward_velocity" || key == "control.nmpc.feedforward_input" ||
           key == "control.nmpc.feedforward_target_motion" || key == "control.nmpc.preview" ||
           key.rfind("control.nmpc.convergence.", 0) == 0));
  }
}

TEST_CASE("bad NMPC config values are rejected naming the key and the limit") {
  const auto rejects = [](const std::string& key, const std::string& value,
                          const std::string& what) {
    auto cfg = config::Config::from_string("{}");
    cfg.set(key, value);
    CHECK_THROWS_WITH(NmpcSettings::from_config(cfg),
                      Catch::Contains(key) && Catch::Contains(what));
  };
  rejects("control.nmpc.steps", "0", "out of range [1, 500]");
  rejects("control.nmpc.horizon_s", "-1", "out of range");
  rejects("control.nmpc.gmres_iterations", "1000", "out of range [1, 100]");
  rejects("control.nmpc.q", "[1, 1, 8]", "list of 6");
  rejects("control.nmpc.r", "[1.5, 1.5, 0, 3.1]", "element 2 = 0 is out of range");
  rejects("control.nmpc.jacobian", "exact", "analytic | finite_difference");
  rejects("control.nmpc.dummy_weight", "0", "out of range");
  rejects("model.velocity_damping", "1", "out of range");
}

TEST_CASE("settings built in code are validated when the solver is constructed") {
  NmpcSettings s;
  s.steps = 0;
  CHECK_THROWS_WITH(control::NmpcSolver(s),
                    Catch::Contains("control.nmpc.steps") && Catch::Contains("0 is out of range"));
  s = NmpcSettings{};
  s.r[3] = -1;
  CHECK_THROWS_WITH(control::NmpcSolver(s),
                    Catch::Contains("control.nmpc.r") && Catch::Contains("element 3 = -1"));
  s = NmpcSettings{};
  s.zeta = std::nan("");
  CHECK_THROWS_WITH(control::NmpcSolver(s), Catch::Contains("control.nmpc.zeta"));
  s = NmpcSettings{};
  s.model.velocity_gain = 0;
  CHECK_THROWS_WITH(control::NmpcSolver(s), Catch::Contains("model.velocity_gain"));
  CHECK_NOTHROW(control::NmpcSolver(NmpcSettings{}));
}
