// quadtrackd: the flight-controller daemon. Wiring only: the command line,
// the layered config (validated at once: exit 78 with one line naming the
// key), logging, then daemon::Daemon runs until a signal or the end of the flight.
#include <fcntl.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/daemon.hpp"
#include "quadtrack/daemon/io/flight_log.hpp"
#include "quadtrack/daemon/io/pcap_recorder.hpp"
#include "quadtrack_version.hpp"

namespace {

using namespace quadtrack;

constexpr int kUsageExitCode = 64;  // EX_USAGE
constexpr const char* kDefaultConfig = "/etc/quadtrack/quadtrack.yaml";
constexpr const char* kUsage =
    "usage: quadtrackd [--config FILE] [--set key=value ...] [--check-config]\n"
    "                  [--log-level trace|debug|info|warn|error] [--record FILE.pcap] [--version]\n"
    "  FILE defaults to $QUADTRACK_CONFIG, then /etc/quadtrack/quadtrack.yaml;\n"
    "  QUADTRACK_SET=\"key=value;key=value\" applies before --set.\n";

struct Args {
  std::string config;
  std::vector<std::string> sets;
  bool check_config = false;
  bool version = false;
  std::string log_level = "info";
  std::string record;
};

bool parse(int argc, char** argv, Args& args) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&](std::string& target) {
      if (i + 1 >= argc) {
        std::cerr << "quadtrackd: " << a << " needs a value\n";
        return false;
      }
      target = argv[++i];
      return true;
    };
    if (a == "--config") {
      if (!value(args.config)) return false;
    } else if (a == "--set") {
      std::string s;
      if (!value(s)) return false;
      args.sets.push_back(s);
    } else if (a == "--check-config") {
      args.check_config = true;
    } else if (a == "--version") {
      args.version = true;
    } else if (a == "--log-level") {
      if (!value(args.log_level)) return false;
      if (args.log_level != "trace" && args.log_level != "debug" && args.log_level != "info" &&
          args.log_level != "warn" && args.log_level != "error") {
        std::cerr << "quadtrackd: --log-level '" << args.log_level
                  << "' is not one of trace, debug, info, warn, error\n";
        return false;
      }
    } else if (a == "--record") {
      if (!value(args.record)) return false;
    } else if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else {
      std::cerr << "quadtrackd: unknown argument '" << a << "'\n";
      return false;
    }
  }
  if (args.config.empty()) {
    const char* env = std::getenv("QUADTRACK_CONFIG");
    args.config = env != nullptr && *env != '\0' ? env : kDefaultConfig;
  }
  return true;
}

// A directory or a file that cannot be read is a config error too (the YAML
// reader would take a directory for an empty file).
void check_readable(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw config::ConfigError("config", "cannot read file '" + path + "': " + std::strerror(errno));
  if (!S_ISREG(st.st_mode))
    throw config::ConfigError("config", "'" + path + "' is not a regular file");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    throw config::ConfigError("config", "cannot read file '" + path + "': " + std::strerror(errno));
  char byte;
  const bool ok = ::read(fd, &byte, 1) >= 0;
  const int error = errno;
  ::close(fd);
  if (!ok)
    throw config::ConfigError("config", "cannot read file '" + path + "': " + std::strerror(error));
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  if (!parse(argc, argv, args)) {
    std::cerr << kUsage;
    return kUsageExitCode;
  }
  if (args.version) {
    std::cout << "quadtrackd " << QUADTRACK_VERSION << "\n";
    return 0;
  }
  auto logger = spdlog::stderr_color_mt("quadtrackd");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(args.log_level));

  daemon::DaemonSettings settings;
  try {
    check_readable(args.config);
    const config::Config config = config::load_layered(args.config, args.sets);
    settings = daemon::DaemonSettings::from_config(config);
    for (const char* section : daemon::kDaemonSections) config.reject_unknown({section});
  } catch (const config::ConfigError& error) {
    std::cerr << "quadtrackd: config error: " << error.what() << "\n";
    return config::kConfigExitCode;
  }
  std::string dir_error;
  if (!daemon::FlightLog::prepare_dir(settings.flight_log, dir_error)) {
    std::cerr << "quadtrackd: config error: " << dir_error << "\n";
    return config::kConfigExitCode;
  }
  if (args.check_config) {
    std::cout << "quadtrackd: " << args.config << ": ok\n";
    return 0;
  }
  try {
    daemon::Daemon d(std::move(settings), {args.record, QUADTRACK_VERSION, args.config});
    return d.run();
  } catch (const config::ConfigError& error) {
    std::cerr << "quadtrackd: config error: " << error.what() << "\n";
    return config::kConfigExitCode;
  } catch (const daemon::PcapRecorderError& error) {
    std::cerr << "quadtrackd: " << error.what() << "\n";
    return daemon::kExitCantCreate;
  } catch (const std::exception& error) {
    spdlog::error("quadtrackd: {}", error.what());
    return daemon::kExitSoftware;
  }
}
