#include "quadtrack/sim/sim_faults.hpp"

#include "quadtrack/config/config.hpp"

namespace quadtrack::sim {

namespace {
FaultWindow window(const config::Config& c, const std::string& prefix) {
  FaultWindow w;
  w.at_s = c.get_double(prefix + ".at_s", w.at_s, -1.0, 86400.0);
  w.duration_s = c.get_double(prefix + ".duration_s", w.duration_s, 0.0, 86400.0);
  return w;
}
}  // namespace

SimFaultSettings SimFaultSettings::from_config(const config::Config& c, const std::string& prefix) {
  SimFaultSettings s;
  s.mocap_blackout = window(c, prefix + ".mocap_blackout");
  s.navdata_blackout = window(c, prefix + ".navdata_blackout");
  return s;
}

}  // namespace quadtrack::sim
