// The measurements the state estimator takes: a world pose (motion capture)
// and a vehicle-frame velocity (navdata).
#pragma once

namespace quadtrack::estimation {

// A world-frame pose (W: x forward, y left, z up; psi counter-clockwise).
struct PoseMeasurement {
  double t_s = 0;  // measurement time on the controller's clock
  double x = 0, y = 0, z = 0;
  double psi = 0;  // rad, any branch
};

// Vehicle-frame velocity as the drone reports it.
struct VelocityMeasurement {
  double t_s = 0;
  double vx_V = 0, vy_V = 0;  // m/s
};

}  // namespace quadtrack::estimation
