// `quadtrack-sim run`: flies the configured mission in-process (Controller
// against the simulated plant) as fast as possible, prints one JSON summary
// line and optionally writes the flight CSV.
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/control/mission_schema.hpp"
#include "quadtrack/sim/flight/flight.hpp"

namespace quadtrack::sim_tool {
namespace {

constexpr int kUsageExitCode = 64;       // EX_USAGE
constexpr int kSoftwareExitCode = 70;    // EX_SOFTWARE
constexpr int kCantCreateExitCode = 73;  // EX_CANTCREAT
constexpr const char* kRunUsage =
    "usage: quadtrack-sim run --config FILE [--set key=value ...] [--duration S] [--out "
    "flight.csv]\n";

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

struct RunArgs {
  std::string config;
  std::vector<std::string> sets;
  std::string duration;
  std::string out;
};

// Returns false (after printing why) on a malformed command line.
bool parse(const std::vector<std::string>& args, RunArgs& parsed) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const auto value = [&](std::string& target) {
      if (i + 1 >= args.size()) {
        std::cerr << "quadtrack-sim run: " << a << " needs a value\n";
        return false;
      }
      target = args[++i];
      return true;
    };
    if (a == "--config") {
      if (!value(parsed.config)) return false;
    } else if (a == "--set") {
      std::string assignment;
      if (!value(assignment)) return false;
      parsed.sets.push_back(assignment);
    } else if (a == "--duration") {
      if (!value(parsed.duration)) return false;
    } else if (a == "--out") {
      if (!value(parsed.out)) return false;
    } else {
      std::cerr << "quadtrack-sim run: unknown argument '" << a << "'\n";
      return false;
    }
  }
  if (parsed.config.empty()) {
    std::cerr << "quadtrack-sim run: --config is required\n";
    return false;
  }
  return true;
}

}  // namespace

int run_command(const std::vector<std::string>& args) {
  RunArgs parsed;
  if (!parse(args, parsed)) {
    std::cerr << kRunUsage;
    return kUsageExitCode;
  }
  // --duration is mission.duration_s, validated by the same getter.
  if (!parsed.duration.empty()) parsed.sets.push_back("mission.duration_s=" + parsed.duration);
  try {
    const config::Config config = config::load_layered(parsed.config, parsed.sets);
    sim::FlightSimulator simulator = sim::FlightSimulator::from_config(config);
    const std::string mission =
        config.get_string("mission.type", std::string(control::kMissionSchema.choice("type")));
    config.reject_unknown({"control", "mission", "model", "plant", "sim.flight", "sim.target"});

    const sim::FlightResult result = simulator.run();
    if (!parsed.out.empty()) {
      std::ofstream csv(parsed.out);
      if (!csv) {
        std::cerr << "quadtrack-sim run: cannot write '" << parsed.out << "'\n";
        return kCantCreateExitCode;
      }
      sim::write_flight_csv(csv, result.rows);
      if (!csv.flush()) {
        std::cerr << "quadtrack-sim run: error writing '" << parsed.out << "'\n";
        return kCantCreateExitCode;
      }
    }
    std::string json = sim::to_json(result.summary);
    json.insert(1, "\"config\":" + json_string(parsed.config) +
                       ",\"mission\":" + json_string(mission) + ",");
    std::cout << json << std::endl;
    return EXIT_SUCCESS;
  } catch (const config::ConfigError& error) {
    std::cerr << "quadtrack-sim: config error: " << error.what() << "\n";
    return config::kConfigExitCode;
  } catch (const YAML::Exception& error) {  // a defect in a config reader: still one line and 78
    std::cerr << "quadtrack-sim: config error: config: " << config::detail::one_line(error.what())
              << "\n";
    return config::kConfigExitCode;
  } catch (const std::exception& error) {
    std::cerr << "quadtrack-sim run: " << error.what() << "\n";
    return kSoftwareExitCode;
  }
}

}  // namespace quadtrack::sim_tool
