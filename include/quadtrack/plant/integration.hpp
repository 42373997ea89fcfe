// How both plants integrate: whole RK4 steps of 1 / rate_hz, then the
// remainder, so that any dt is exact and the result does not depend on how
// the caller slices time.
#pragma once

namespace quadtrack::plant {

// One classic Runge-Kutta step of h for dx/dt = f(x) (the input held over the step).
template <typename Vector, typename Derivative>
Vector rk4_step(const Vector& x, double h, const Derivative& f) {
  const Vector k1 = f(x);
  const Vector k2 = f(Vector(x + 0.5 * h * k1));
  const Vector k3 = f(Vector(x + 0.5 * h * k2));
  const Vector k4 = f(Vector(x + h * k3));
  return x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
}

// Adds dt to `pending_s` and calls substep(h) for whole steps of `step_s`, then
// once for the remainder; `pending_s` is left at 0.
template <typename Substep>
void advance_in_steps(double& pending_s, double dt, double step_s, const Substep& substep) {
  pending_s += dt;
  while (pending_s >= step_s * (1.0 - 1e-9)) {
    substep(step_s);
    pending_s -= step_s;
  }
  if (pending_s > 1e-12) substep(pending_s);
  pending_s = 0.0;
}

}  // namespace quadtrack::plant
