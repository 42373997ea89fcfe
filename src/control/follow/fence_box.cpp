#include "quadtrack/control/follow/fence_box.hpp"

#include "quadtrack/config/schema.hpp"

namespace quadtrack::control {

FenceBox FenceBox::from_config(const config::Config& c) {
  const config::SchemaReader r(c, kGeofenceSchema, "geofence");
  FenceBox b;
  b.enabled = r.flag("enabled");
  b.min = corner(r.list<3>("min_m"));
  b.max = corner(r.list<3>("max_m"));
  return b;
}

}  // namespace quadtrack::control
