#include <algorithm>
#include <cstdio>
#include <vector>

#include "quadtrack/config/schema.hpp"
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

}  // namespace

NmpcSettings NmpcSettings::from_config(const config::Config& config, const std::string& prefix) {
  const config::SchemaReader r(config, kNmpcSchema, prefix);
  NmpcSettings s;
  s.horizon_s = r.number("horizon_s");
  s.horizon_alpha = r.number("horizon_alpha");
  s.steps = r.integer("steps");
  s.gmres_iterations = r.integer("gmres_iterations");
  s.zeta = r.number("zeta");
  s.q = r.list<6>("q");
  s.r = r.list<4>("r");
  s.qf = r.list<6>("qf");
  s.dummy_weight = r.number("dummy_weight");
  s.jacobian = r.choice("jacobian") == "analytic" ? NmpcJacobian::kAnalytic
                                                  : NmpcJacobian::kFiniteDifference;
  s.fd_step = r.number("fd_step");
  s.max_dt_s = r.number("max_dt_s");
  s.init_tolerance = r.number("init_tolerance");
  s.init_max_iterations = r.integer("init_max_iterations");
  s.init_gmres_iterations = r.integer("init_gmres_iterations");
  s.divergence_threshold = r.number("divergence_threshold");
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
