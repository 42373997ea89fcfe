// A polyline of targets flown at constant speed: waypoint lists and the
// paper's square (a = 1.5 m at 0.2 m/s, z = 1.5 m). Each leg is one segment;
// yaw is interpolated along a leg. A closed path returns to its first point
// and may be flown several laps (or without end).
#pragma once

#include <vector>

#include "quadtrack/control/reference/reference.hpp"

namespace quadtrack::control {

class PathReference final : public Reference {
 public:
  // `points`: at least one; legs of (near) zero length are dropped. `speed_mps`
  // along the 3-D path, > 0. `laps` >= 1, or 0 for a closed path without end.
  // Throws std::invalid_argument on bad arguments.
  PathReference(const std::vector<Target>& points, double speed_mps, bool closed, int laps = 1);

  // The square of side `side_m` with its first corner at (x0, y0), first leg along +x,
  // counter-clockwise (or clockwise: first leg along +x, then -y).
  static PathReference square(double side_m, double speed_mps, double altitude_m, double x0,
                              double y0, double yaw_rad, bool clockwise, int laps);

  ReferenceSample sample(double t) const override;
  const char* name() const override { return "path"; }
  bool known_in_advance() const override { return true; }

  int legs_per_lap() const { return static_cast<int>(legs_.size()); }
  double lap_duration_s() const { return lap_duration_s_; }
  // Total duration; infinite for an endless loop.
  double duration_s() const;

 private:
  struct Leg {
    Target from, to;
    double t_start, duration;
  };
  std::vector<Leg> legs_;
  Target first_;
  double lap_duration_s_ = 0;
  int laps_ = 1;
};

}  // namespace quadtrack::control
