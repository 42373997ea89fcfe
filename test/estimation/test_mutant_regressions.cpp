// Tests that kill seeded faults (tools/mutants.txt) the rest of the suite let
// through: every field of a measurement is checked for non-finite values.
#include <catch2/catch.hpp>
#include <limits>

#include "quadtrack/estimation/state_estimator.hpp"

using namespace quadtrack::estimation;

TEST_CASE("a non-finite value in any field of a pose or a velocity is rejected") {
  for (const double bad :
       {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()}) {
    for (int field = 0; field < 5; ++field) {
      StateEstimator est;
      double values[5] = {0.01, 0.1, 0.2, 1.0, 0.3};  // t, x, y, z, psi
      values[field] = bad;
      EstimatorInput in;
      in.t_s = 0.01;
      in.has_pose = true;
      in.pose = {values[0], values[1], values[2], values[3], values[4]};
      Estimate e;
      est.update(in, e);
      INFO("pose field " << field << " = " << bad);
      CHECK(e.pose_result == MeasurementResult::kNonFinite);
      CHECK(e.status == EstimateStatus::kNoPose);
      CHECK(est.counters().rejected_non_finite == 1);
    }
    for (int field = 0; field < 3; ++field) {
      StateEstimator est;
      double values[3] = {0.01, 0.5, -0.5};  // t, vx_V, vy_V
      values[field] = bad;
      EstimatorInput in;
      in.t_s = 0.01;
      in.has_velocity = true;
      in.velocity = {values[0], values[1], values[2]};
      Estimate e;
      est.update(in, e);
      INFO("velocity field " << field << " = " << bad);
      CHECK(e.velocity_result == MeasurementResult::kNonFinite);
      CHECK(est.counters().rejected_non_finite == 1);
      CHECK(est.counters().velocities == 0);
    }
  }
}
