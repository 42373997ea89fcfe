#include "quadtrack/control/path_reference.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace quadtrack::control {
namespace {
constexpr double kMinLegLength = 1e-9;  // m
}

PathReference::PathReference(const std::vector<Target>& points, double speed_mps, bool closed,
                             int laps)
    : laps_(laps) {
  if (points.empty()) throw std::invalid_argument("path needs at least one point");
  if (!(speed_mps > 0) || !std::isfinite(speed_mps))
    throw std::invalid_argument("path speed must be > 0");
  if (laps < 0 || (laps == 0 && !closed))
    throw std::invalid_argument("laps must be >= 1 (0 = endless, closed paths only)");
  for (const auto& p : points) {
    if (!p.allFinite()) throw std::invalid_argument("path point is not finite");
  }
  first_ = points.front();
  std::vector<Target> corners = points;
  if (closed) corners.push_back(points.front());
  double t = 0;
  for (std::size_t i = 0; i + 1 < corners.size(); ++i) {
    const double length = (corners[i + 1].head<3>() - corners[i].head<3>()).norm();
    if (length < kMinLegLength) continue;
    legs_.push_back({corners[i], corners[i + 1], t, length / speed_mps});
    t += length / speed_mps;
  }
  lap_duration_s_ = t;
  if (legs_.empty()) laps_ = 1;  // a single point: hover there
}

PathReference PathReference::square(double side_m, double speed_mps, double altitude_m, double x0,
                                    double y0, double yaw_rad, bool clockwise, int laps) {
  if (!(side_m > 0)) throw std::invalid_argument("square side must be > 0");
  const double sy = clockwise ? -side_m : side_m;
  const std::vector<Target> corners{{x0, y0, altitude_m, yaw_rad},
                                    {x0 + side_m, y0, altitude_m, yaw_rad},
                                    {x0 + side_m, y0 + sy, altitude_m, yaw_rad},
                                    {x0, y0 + sy, altitude_m, yaw_rad}};
  return PathReference(corners, speed_mps, true, laps);
}

double PathReference::duration_s() const {
  if (laps_ == 0) return std::numeric_limits<double>::infinity();
  return lap_duration_s_ * laps_;
}

ReferenceSample PathReference::sample(double t) const {
  ReferenceSample s;
  // !(t > 0): a NaN time is the start too (a NaN reaching the segment's int
  // conversion below is undefined behaviour: UBSan in the property test).
  if (legs_.empty() || !(t > 0)) {
    s.w = first_;
    s.finished = legs_.empty();
    return s;
  }
  const int n = legs_per_lap();
  if (t >= duration_s()) {
    s.w = legs_.back().to;
    s.segment = n * laps_;
    s.finished = true;
    return s;
  }
  // A time so large that t / lap overflows (the property test's 1e308 s) has no
  // lap: it is taken in the first one, so the int conversion below stays defined.
  double lap = std::floor(t / lap_duration_s_);
  if (!std::isfinite(lap)) lap = 0.0;
  const double tl = t - lap * lap_duration_s_;
  // Few legs: a linear scan is cheaper than a search and allocation-free.
  int i = 0;
  while (i + 1 < n && tl >= legs_[static_cast<std::size_t>(i + 1)].t_start) ++i;
  const Leg& leg = legs_[static_cast<std::size_t>(i)];
  const double a = std::min(1.0, (tl - leg.t_start) / leg.duration);
  s.w = leg.from + a * (leg.to - leg.from);
  s.w_dot = (leg.to - leg.from) / leg.duration;
  // The segment number wraps after a million laps (an int must hold it).
  s.segment = static_cast<int>(std::fmod(lap, 1e6)) * n + i;
  return s;
}

}  // namespace quadtrack::control
