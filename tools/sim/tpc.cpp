// `quadtrack-sim tpc`: the controller's TargetPositionControl on one channel of a
// loop x = PT1_T(x_des(t - L)) (a first-order lag behind a dead time, zero-order
// hold at the step dt), fed a reference from stdin. quadtrack-tune predicts a
// flight with it, so the TPC it designs for is the one the daemon flies.
//
//   stdin:  one sample a line, `w segment` (m, the mission segment)
//   stdout: one line a sample, `x shift` (the loop's position at that sample, then
//           the TPC's x_des - w), each to 17 significant digits
//
// Per sample k: x[k] is the loop's state, the TPC's update sees w[k], x[k] and
// dt and gives x_des[k]; the lag is then driven for dt by x_des[k - n] (x_des[0]
// before that), n = round(L / dt). The TPC settings are the config's
// control.tpc keys (--config, --set), validated as the daemon validates them.
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "commands.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/control/tpc.hpp"

namespace quadtrack::sim_tool {
namespace {

constexpr int kUsageExitCode = 64;    // EX_USAGE
constexpr int kDataErrExitCode = 65;  // EX_DATAERR
constexpr const char* kTpcUsage =
    "usage: quadtrack-sim tpc --dt S --lag-s T [--delay-s L] [--x0 M] [--channel x|y|z]\n"
    "                         [--config FILE] [--set control.tpc.KEY=VALUE ...] < reference\n";
constexpr double kMaxDelayS = 10.0;

struct LoopArgs {
  double dt = 0;
  double lag_s = 0;
  double delay_s = 0;
  double x0 = 0;
  int channel = 0;
  std::string config;
  std::vector<std::string> sets;
};

// A number within [min, max] (NaN refused), or false after one line naming the option.
bool number(const std::string& option, const std::string& text, double min, double max,
            double& out) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(value >= min && value <= max)) {
    std::cerr << "quadtrack-sim tpc: " << option << " " << text << ": must be a number in [" << min
              << ", " << max << "]\n";
    return false;
  }
  out = value;
  return true;
}

bool parse(const std::vector<std::string>& args, LoopArgs& parsed) {
  bool have_dt = false, have_lag = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (i + 1 >= args.size()) {
      std::cerr << "quadtrack-sim tpc: " << (a.rfind("--", 0) == 0 ? a + " needs a value"
                                                                     : "unknown argument '" + a + "'")
                << "\n";
      return false;
    }
    const std::string& v = args[++i];
    bool ok = true;
    if (a == "--dt") {
      ok = have_dt = number(a, v, 1e-4, 1.0, parsed.dt);
    } else if (a == "--lag-s") {
      ok = have_lag = number(a, v, 1e-4, 1e4, parsed.lag_s);
    } else if (a == "--delay-s") {
      ok = number(a, v, 0.0, kMaxDelayS, parsed.delay_s);
    } else if (a == "--x0") {
      ok = number(a, v, -1e6, 1e6, parsed.x0);
    } else if (a == "--channel") {
      parsed.channel = v == "x" ? 0 : v == "y" ? 1 : v == "z" ? 2 : -1;
      if (parsed.channel < 0) std::cerr << "quadtrack-sim tpc: --channel " << v << ": x, y or z\n";
      ok = parsed.channel >= 0;
    } else if (a == "--config") {
      parsed.config = v;
    } else if (a == "--set") {
      if (v.rfind("control.tpc.", 0) != 0) {
        std::cerr << "quadtrack-sim tpc: --set " << v << ": only control.tpc.* keys\n";
        return false;
      }
      parsed.sets.push_back(v);
    } else {
      std::cerr << "quadtrack-sim tpc: unknown argument '" << a << "'\n";
      return false;
    }
    if (!ok) return false;
  }
  if (!have_dt || !have_lag) {
    std::cerr << "quadtrack-sim tpc: --dt and --lag-s are required\n";
    return false;
  }
  return true;
}

control::TpcSettings settings(const LoopArgs& parsed) {
  if (!parsed.config.empty()) {
    const config::Config c = config::load_layered(parsed.config, parsed.sets);
    return control::TpcSettings::from_config(c);
  }
  config::Config c;
  for (const std::string& s : parsed.sets) c.set_assignment(s);
  const control::TpcSettings s = control::TpcSettings::from_config(c);
  c.reject_unknown({"control.tpc"});
  return s;
}

}  // namespace

int tpc_command(const std::vector<std::string>& args) {
  LoopArgs parsed;
  if (!parse(args, parsed)) {
    std::cerr << kTpcUsage;
    return kUsageExitCode;
  }
  control::TpcSettings tpc_settings;
  try {
    tpc_settings = settings(parsed);
  } catch (const config::ConfigError& error) {
    std::cerr << "quadtrack-sim: config error: " << error.what() << "\n";
    return config::kConfigExitCode;
  } catch (const YAML::Exception& error) {
    std::cerr << "quadtrack-sim: config error: config: " << config::detail::one_line(error.what())
              << "\n";
    return config::kConfigExitCode;
  }
  control::TargetPositionControl tpc(tpc_settings);
  const int c = parsed.channel;
  const double a = std::exp(-parsed.dt / parsed.lag_s);
  // Round half to even, as the tool's Python did: the same dead time in samples.
  const auto n = static_cast<std::size_t>(std::nearbyint(parsed.delay_s / parsed.dt));
  std::vector<double> history(n + 1);  // x_des of the last n + 1 samples, by k % (n + 1)
  double first = 0, x = parsed.x0;
  // Read whole, parsed with strtod and written in one piece: a design search runs this
  // a hundred times on 16000 samples.
  const std::string input{std::istreambuf_iterator<char>(std::cin), std::istreambuf_iterator<char>()};
  std::string output;
  output.reserve(input.size() * 3);
  char text[64];
  std::size_t k = 0;
  for (std::size_t begin = 0; begin < input.size(); ++k) {
    std::size_t end = input.find('\n', begin);
    if (end == std::string::npos) end = input.size();
    const std::string line = input.substr(begin, end - begin);
    begin = end + 1;
    char* after_w = nullptr;
    char* after_segment = nullptr;
    const double w = std::strtod(line.c_str(), &after_w);
    const long segment = std::strtol(after_w, &after_segment, 10);
    const bool rest_blank =
        line.find_first_not_of(" \t\r", static_cast<std::size_t>(after_segment - line.c_str())) ==
        std::string::npos;
    if (after_w == line.c_str() || after_segment == after_w || !rest_blank || !std::isfinite(w) ||
        segment < INT_MIN || segment > INT_MAX) {
      std::cerr << "quadtrack-sim tpc: stdin line " << k + 1 << ": '" << line.substr(0, 80)
                << "': expected `w segment` (a finite number, an integer)\n";
      return kDataErrExitCode;
    }
    control::TpcInput in;
    in.reference.w(c) = w;
    in.reference.segment = static_cast<int>(segment);
    in.x(c) = x;
    in.dt = parsed.dt;
    control::TpcOutput o;
    tpc.update(in, o);
    const double x_des = o.x_des(c);
    if (k == 0) first = x_des;
    history[k % (n + 1)] = x_des;
    const int length = std::snprintf(text, sizeof text, "%.17g %.17g\n", x, o.shift(c));
    output.append(text, static_cast<std::size_t>(length));
    const double drive = k >= n ? history[(k - n) % (n + 1)] : first;
    x = a * x + (1.0 - a) * drive;
  }
  std::cout << output;
  std::cout.flush();
  return std::cout ? EXIT_SUCCESS : kDataErrExitCode;
}

}  // namespace quadtrack::sim_tool
