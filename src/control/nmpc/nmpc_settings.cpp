#include <algorithm>
#include <cstdio>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/control/nmpc/nmpc_solver.hpp"

namespace quadtrack::control {
namespace {

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

template <std::size_t n>
std::string list(const std::array<double, n>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) text += (i ? ", " : "") + number(values[i]);
  return text + "]";
}

// A config list of exactly n numbers in [min, max].
template <std::size_t n>
std::array<double, n> get_array(const config::Config& config, const std::string& key,
                                const std::array<double, n>& default_value, double min,
                                double max) {
  const auto values = config.get_doubles(
      key, std::vector<double>(default_value.begin(), default_value.end()), min, max);
  std::array<double, n> out{};
  std::copy(values.begin(), values.end(), out.begin());
  return out;
}

}  // namespace

NmpcSettings NmpcSettings::from_config(const config::Config& config, const std::string& prefix) {
  const NmpcSettings d;
  const auto key = [&](const char* name) { return prefix + "." + name; };
  NmpcSettings s;
  s.horizon_s = config.get_double(key("horizon_s"), d.horizon_s, 0.01, 30);
  s.horizon_alpha = config.get_double(key("horizon_alpha"), d.horizon_alpha, 0.01, 1000);
  s.steps = config.get_int(key("steps"), d.steps, 1, 500);
  s.gmres_iterations = config.get_int(key("gmres_iterations"), d.gmres_iterations, 1, 100);
  s.zeta = config.get_double(key("zeta"), d.zeta, 0.01, 1e6);
  s.q = get_array(config, key("q"), d.q, 0, 1e6);
  s.r = get_array(config, key("r"), d.r, 1e-6, 1e6);
  s.qf = get_array(config, key("qf"), d.qf, 0, 1e6);
  s.dummy_weight = config.get_double(key("dummy_weight"), d.dummy_weight, 1e-6, 10);
  s.jacobian =
      config.get_enum(key("jacobian"), "analytic", {"analytic", "finite_difference"}) == "analytic"
          ? NmpcJacobian::kAnalytic
          : NmpcJacobian::kFiniteDifference;
  s.fd_step = config.get_double(key("fd_step"), d.fd_step, 1e-12, 1e-2);
  s.max_dt_s = config.get_double(key("max_dt_s"), d.max_dt_s, 1e-4, 10);
  s.init_tolerance = config.get_double(key("init_tolerance"), d.init_tolerance, 1e-14, 1);
  s.init_max_iterations =
      config.get_int(key("init_max_iterations"), d.init_max_iterations, 1, 1000);
  s.init_gmres_iterations =
      config.get_int(key("init_gmres_iterations"), d.init_gmres_iterations, 1, 1000);
  s.divergence_threshold =
      config.get_double(key("divergence_threshold"), d.divergence_threshold, 1e-9, 1e12);
  s.model = model::ModelParameters::from_config(config, "model");
  return s;
}

// Writes the settings into a config and reads them back through the getters,
// so code-built settings fail with the same key, value and limit as a file.
void NmpcSettings::validate(const std::string& prefix) const {
  config::Config c;
  const auto set = [&](const char* name, const std::string& value) {
    c.set(prefix + "." + name, value);
  };
  set("horizon_s", number(horizon_s));
  set("horizon_alpha", number(horizon_alpha));
  set("steps", std::to_string(steps));
  set("gmres_iterations", std::to_string(gmres_iterations));
  set("zeta", number(zeta));
  set("q", list(q));
  set("r", list(r));
  set("qf", list(qf));
  set("dummy_weight", number(dummy_weight));
  set("jacobian", jacobian == NmpcJacobian::kAnalytic ? "analytic" : "finite_difference");
  set("fd_step", number(fd_step));
  set("max_dt_s", number(max_dt_s));
  set("init_tolerance", number(init_tolerance));
  set("init_max_iterations", std::to_string(init_max_iterations));
  set("init_gmres_iterations", std::to_string(init_gmres_iterations));
  set("divergence_threshold", number(divergence_threshold));
  c.set("model.velocity_damping", number(model.velocity_damping));
  c.set("model.velocity_gain", number(model.velocity_gain));
  c.set("model.climb_gain", number(model.climb_gain));
  c.set("model.yaw_rate_gain", number(model.yaw_rate_gain));
  (void)from_config(c, prefix);
}

}  // namespace quadtrack::control
