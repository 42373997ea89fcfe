#include "quadtrack/control/follow/fence_box.hpp"

#include "quadtrack/config/config.hpp"

namespace quadtrack::control {

FenceBox FenceBox::from_config(const config::Config& c) {
  const FenceBox d;
  FenceBox b;
  b.enabled = c.get_bool("geofence.enabled", d.enabled);
  const auto lo = c.get_doubles("geofence.min_m", {d.min(0), d.min(1), d.min(2)}, -1000, 1000);
  const auto hi = c.get_doubles("geofence.max_m", {d.max(0), d.max(1), d.max(2)}, -1000, 1000);
  for (int i = 0; i < 3; ++i) {
    b.min(i) = lo[static_cast<std::size_t>(i)];
    b.max(i) = hi[static_cast<std::size_t>(i)];
  }
  return b;
}

}  // namespace quadtrack::control
