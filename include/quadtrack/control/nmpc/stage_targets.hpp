// Beyond the paper: a target per point of the horizon (mission preview). The
// NMPC's stage i, at tau_i = i T(t) / N, tracks sample i of a fixed buffer
// instead of one target held (the paper) or extrapolated over the horizon.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "quadtrack/model/quadrotor_model.hpp"

namespace quadtrack::control {

struct StageTargets {
  // Sized once (capacity = steps + 1: the stages and the horizon's end); the
  // per-tick fill writes into it and never resizes.
  explicit StageTargets(int capacity = 0)
      : x_des(static_cast<std::size_t>(std::max(capacity, 1)), model::State::Zero()),
        u_ref(static_cast<std::size_t>(std::max(capacity, 1)), model::Control::Zero()) {}

  int capacity() const { return static_cast<int>(x_des.size()); }

  double dtau = 0;  // s between samples: sample j is the target at tau = j dtau
  int count = 1;    // samples in use, [1, capacity]
  std::vector<model::State> x_des;
  std::vector<model::Control> u_ref;

  // The target at tau along the horizon: exact at the samples, linear between,
  // the last sample held beyond (the continuation looks at T(t + h) > T(t)).
  model::State x_des_at(double tau) const { return at(x_des, tau); }
  model::Control u_ref_at(double tau) const { return at(u_ref, tau); }

  bool all_finite() const {
    if (count < 1 || count > capacity() || !std::isfinite(dtau) || dtau < 0) return false;
    for (int j = 0; j < count; ++j) {
      if (!x_des[static_cast<std::size_t>(j)].allFinite() ||
          !u_ref[static_cast<std::size_t>(j)].allFinite()) {
        return false;
      }
    }
    return true;
  }

 private:
  template <typename V>
  V at(const std::vector<V>& samples, double tau) const {
    if (!(dtau > 0) || count == 1 || !(tau > 0)) return samples[0];
    const double position = tau / dtau;
    const int j = static_cast<int>(position);
    if (j >= count - 1) return samples[static_cast<std::size_t>(count - 1)];
    const double f = position - j;
    return (1.0 - f) * samples[static_cast<std::size_t>(j)] +
           f * samples[static_cast<std::size_t>(j + 1)];
  }
};

}  // namespace quadtrack::control
