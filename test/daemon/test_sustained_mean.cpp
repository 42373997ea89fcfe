// SustainedMean, the one judgement of both in-flight monitors: the mean over
// the last window, judged from half a window on, latched after sustain_s
// above the limit; a restart (a gap) keeps a latch, a clear forgets it.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "quadtrack/daemon/sustained_mean.hpp"

using quadtrack::daemon::SustainedMean;
using quadtrack::daemon::SustainedMeanSettings;

namespace {
const Eigen::Vector2d kZero = Eigen::Vector2d::Zero();

// Samples `e` every 10 ms for `seconds` from `t`; returns whether it latched.
bool feed(SustainedMean& m, const Eigen::Vector2d& e, double seconds, double& t) {
  bool latched = false;
  for (const double end = t + seconds - 1e-9; t < end; t += 0.01) latched = m.add(t, e, kZero);
  return latched;
}
}  // namespace

TEST_CASE("sustained mean: the mean of the last window - judged from half a window") {
  SustainedMean m(SustainedMeanSettings{0.3, 10.0, 0.3});  // a limit it never reaches
  double t = 0;
  feed(m, Eigen::Vector2d(1, 0), 0.1, t);
  CHECK(m.mean().norm() == 0);  // under half a window: not judged yet
  feed(m, Eigen::Vector2d(1, 0), 0.1, t);
  CHECK(m.mean().x() == Approx(1));
  // A window later the old samples are gone: the mean is the new value alone.
  feed(m, Eigen::Vector2d(0, 0.1), 0.35, t);
  CHECK(m.mean().x() == Approx(0).margin(1e-12));
  CHECK(m.mean().y() == Approx(0.1));
  CHECK(m.largest() == Approx(1));
}

TEST_CASE("sustained mean: above the limit for sustain_s latches - not sooner") {
  const SustainedMeanSettings s{0.3, 0.15, 0.3};
  SustainedMean m(s);
  double t = 0;
  CHECK_FALSE(feed(m, Eigen::Vector2d(0.1, 0.1), 1.0, t));  // 0.14 < 0.15
  const double from = t;
  while (!m.add(t, Eigen::Vector2d(0.2, 0), kZero)) t += 0.01;
  CHECK(t - from >= s.sustain_s);
  CHECK(t - from <= s.window_s + s.sustain_s + 0.02);
  CHECK(m.latched());
  // Latched: later samples change nothing; a restart keeps it, a clear forgets it.
  CHECK(m.add(t + 1, kZero, kZero));
  m.restart();
  CHECK(m.latched());
  m.clear();
  CHECK_FALSE(m.latched());
  CHECK(m.largest() == 0);
}

TEST_CASE("sustained mean: dropping below the limit restarts the sustain time") {
  const SustainedMeanSettings s{0.1, 0.15, 0.3};
  SustainedMean m(s);
  double t = 0;
  for (int i = 0; i < 5; ++i) {
    CHECK_FALSE(feed(m, Eigen::Vector2d(0.3, 0), 0.25, t));  // above, not long enough
    CHECK_FALSE(feed(m, kZero, 0.2, t));
  }
  CHECK(m.largest() > s.limit);
}

TEST_CASE("sustained mean: a non-finite sample is skipped - never judged a pass or a fault") {
  SustainedMean m;
  double t = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CHECK_FALSE(feed(m, Eigen::Vector2d(nan, 0), 2.0, t));
  CHECK(m.mean().norm() == 0);
  CHECK_FALSE(m.add(nan, Eigen::Vector2d(1, 1), kZero));
  // A full window of capacity: the oldest goes first, the mean stays right.
  SustainedMean dense(SustainedMeanSettings{10.0, 0.5, 0.0});
  double u = 0;
  for (std::size_t i = 0; i < 2 * SustainedMean::kCapacity; ++i, u += 0.01)
    dense.add(u, Eigen::Vector2d(i < SustainedMean::kCapacity ? 0.0 : 0.4, 0), kZero);
  CHECK(dense.mean().x() == Approx(0.4));
  CHECK_FALSE(dense.latched());
}
