// An axis-aligned box in the world frame that a followed reference is kept
// in: the geofence (geofence.*) shrunk by a margin, so that the drone, which
// lags and overshoots its reference a little, stays inside the fence itself.
#pragma once

#include <Eigen/Core>
#include <array>

#include "quadtrack/control/follow/geofence_schema.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::control {

struct FenceBox {
  static Eigen::Vector3d corner(const std::array<double, 3>& p) { return {p[0], p[1], p[2]}; }

  bool enabled = kGeofenceSchema.flag("enabled");
  Eigen::Vector3d min = corner(kGeofenceSchema.list<3>("min_m"));  // m
  Eigen::Vector3d max = corner(kGeofenceSchema.list<3>("max_m"));  // m

  // The geofence, read with the supervisor's keys and limits (`geofence.*`):
  // one truth for every mission that keeps inside it.
  static FenceBox from_config(const config::Config& config);

  // The box shrunk by margin_m on every side (callers check that it is not empty).
  FenceBox shrunk(double margin_m) const {
    FenceBox b = *this;
    b.min.array() += margin_m;
    b.max.array() -= margin_m;
    return b;
  }
  // Clamps p into the box; where an axis is clamped, the velocity component
  // that points further out is zeroed. Returns true if anything was clamped.
  bool clamp(Eigen::Vector3d& p, Eigen::Vector3d& v) const {
    if (!enabled) return false;
    bool clamped = false;
    for (int i = 0; i < 3; ++i) {
      if (p(i) < min(i)) {
        p(i) = min(i);
        if (v(i) < 0) v(i) = 0;
        clamped = true;
      } else if (p(i) > max(i)) {
        p(i) = max(i);
        if (v(i) > 0) v(i) = 0;
        clamped = true;
      }
    }
    return clamped;
  }
  bool contains(const Eigen::Vector3d& p) const {
    if (!enabled) return true;
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

}  // namespace quadtrack::control
