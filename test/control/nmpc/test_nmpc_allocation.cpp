// update() must not allocate: this executable's global operator new/delete
// count every allocation, and the test reads the count around the updates.
#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <new>

#include "quadtrack/control/nmpc/nmpc_solver.hpp"
#include "quadtrack/plant/plant.hpp"
#include "support/allocation_counter.hpp"

using namespace quadtrack;

TEST_CASE("update() and initialize() allocate nothing - in either Jacobian mode") {
  for (const auto jacobian :
       {control::NmpcJacobian::kAnalytic, control::NmpcJacobian::kFiniteDifference}) {
    control::NmpcSettings settings;
    settings.jacobian = jacobian;
    settings.steps = 30;
    control::NmpcSolver solver(settings);
    plant::Plant plant(plant::PlantSettings{}, model::State::Zero());
    control::NmpcInput in;
    control::NmpcOutput out;
    in.x_des << 1, -1, 1.5, 0, 0, 0;
    REQUIRE(solver.initialize(in, out) == control::NmpcStatus::kOk);

    // The counter works: a vector allocates.
    const long probe = quadtrack::test::allocation_count();
    { std::vector<double> v(3); }
    REQUIRE(quadtrack::test::allocation_count() == probe + 1);

    int ok = 0, faults = 0;
    long in_update = 0;  // counted around update() alone, not the plant
    for (int k = 0; k < 3000; ++k) {
      in.t = k * 0.01;
      in.x = plant.state();
      in.x_des(model::kX) = 1 + 0.2 * in.t;           // a moving target
      if (k == 1500) in.x(model::kY) = std::nan("");  // a refused input on the way
      const long before = quadtrack::test::allocation_count();
      const auto status = solver.update(in, out);
      in_update += quadtrack::test::allocation_count() - before;
      (status == control::NmpcStatus::kOk ? ok : faults) += 1;
      plant.step(out.u, 0.01);
    }
    CHECK(in_update == 0);
    // A re-initialisation (after a fault, say) reuses the same storage.
    const long before = quadtrack::test::allocation_count();
    in.t = 0;
    REQUIRE(solver.initialize(in, out) == control::NmpcStatus::kOk);
    CHECK(quadtrack::test::allocation_count() - before == 0);
    CHECK(ok == 2999);
    CHECK(faults == 1);
  }
}
