#include "quadtrack/sim/sim_faults.hpp"

#include <asio/ip/address_v4.hpp>
#include <cmath>
#include <numbers>

#include "quadtrack/config/config.hpp"

namespace quadtrack::sim {

namespace {
std::array<double, 2> pair(const config::Config& c, const std::string& key,
                           std::array<double, 2> value, double limit) {
  const auto v = c.get_doubles(key, {value[0], value[1]}, -limit, limit);
  return {v[0], v[1]};
}
}  // namespace

SimFaultSettings SimFaultSettings::from_config(const config::Config& c, const std::string& prefix) {
  SimFaultSettings s;
  s.seed = static_cast<std::uint64_t>(c.get_int(prefix + ".seed", 1, 0, 1 << 30));
  s.at = LinkFaultSettings::from_config(c, prefix + ".at");
  s.navdata = LinkFaultSettings::from_config(c, prefix + ".navdata");
  s.mocap = LinkFaultSettings::from_config(c, prefix + ".mocap");
  s.mocap_blackout = FaultWindow::from_config(c, prefix + ".mocap_blackout");
  s.navdata_blackout = FaultWindow::from_config(c, prefix + ".navdata_blackout");

  const std::string reboot = prefix + ".reboot";
  s.reboot.at_s = c.get_double(reboot + ".at_s", s.reboot.at_s, -1.0, 86400.0);
  s.reboot.down_s = c.get_double(reboot + ".down_s", s.reboot.down_s, 0.0, 60.0);
  s.reboot.airborne = c.get_bool(reboot + ".airborne", s.reboot.airborne);

  const std::string wind = prefix + ".wind";
  s.wind.velocity_m_s = pair(c, wind + ".velocity_m_s", s.wind.velocity_m_s, 20.0);
  s.wind.gust_m_s = c.get_double(wind + ".gust_m_s", s.wind.gust_m_s, 0.0, 20.0);
  s.wind.gust_time_constant_s =
      c.get_double(wind + ".gust_time_constant_s", s.wind.gust_time_constant_s, 0.01, 600.0);

  const std::string sag = prefix + ".battery_sag";
  s.battery_sag.at_s = c.get_double(sag + ".at_s", s.battery_sag.at_s, -1.0, 86400.0);
  s.battery_sag.drop_pct = c.get_double(sag + ".drop_pct", s.battery_sag.drop_pct, 0.0, 100.0);

  const std::string spoof = prefix + ".spoof";
  s.spoof.window = FaultWindow::from_config(c, spoof);
  s.spoof.address = c.get_string(spoof + ".address", s.spoof.address);
  asio::error_code error;
  (void)asio::ip::make_address_v4(s.spoof.address, error);
  if (error)
    throw config::ConfigError(spoof + ".address",
                              "'" + s.spoof.address + "' is not an IPv4 address");
  const auto offset = c.get_doubles(spoof + ".offset_m",
                                    {s.spoof.offset_m[0], s.spoof.offset_m[1], s.spoof.offset_m[2]},
                                    -1000.0, 1000.0);
  s.spoof.offset_m = {offset[0], offset[1], offset[2]};
  s.spoof.seqno_ahead = c.get_int(spoof + ".seqno_ahead", s.spoof.seqno_ahead, 0, 1'000'000'000);
  s.spoof.same_port = c.get_bool(spoof + ".same_port", s.spoof.same_port);
  s.spoof.ramp_s = c.get_double(spoof + ".ramp_s", s.spoof.ramp_s, 0.0, 600.0);
  return s;
}

WindModel::WindModel(const WindFault& settings, std::uint64_t seed)
    : settings_(settings), state_(seed) {}

double WindModel::normal() {
  // Box-Muller on the platform-independent uniform numbers.
  const double u1 = 1.0 - uniform01(state_);  // (0, 1]
  const double u2 = uniform01(state_);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

std::array<double, 2> WindModel::update(double dt) {
  if (settings_.gust_m_s > 0 && dt > 0) {
    // Exact discretisation of dg = -g/tau dt + sigma sqrt(2/tau) dW: stationary std sigma.
    const double a = std::exp(-dt / settings_.gust_time_constant_s);
    const double b = settings_.gust_m_s * std::sqrt(1.0 - a * a);
    for (double& g : gust_) g = a * g + b * normal();
  }
  return {settings_.velocity_m_s[0] + gust_[0], settings_.velocity_m_s[1] + gust_[1]};
}

}  // namespace quadtrack::sim
