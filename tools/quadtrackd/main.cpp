// quadtrackd: the flight-controller daemon. Wiring only: the command line,
// the layered config (validated at once: exit 78 with one line naming the
// key), logging, then daemon::Daemon runs until a signal or the end of the flight.
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "quadtrack/common/process_signals.hpp"
#include "quadtrack/config/config.hpp"
#include "quadtrack/daemon/app/daemon.hpp"
#include "quadtrack/config/schema_json.hpp"
#include "quadtrack/daemon/app/daemon_schema.hpp"
#include "quadtrack/daemon/io/flight_log.hpp"
#include "quadtrack/daemon/io/logging.hpp"
#include "quadtrack/daemon/io/pcap_recorder.hpp"
#include "quadtrack_version.hpp"

namespace {

using namespace quadtrack;

constexpr int kUsageExitCode = 64;  // EX_USAGE
constexpr const char* kDefaultConfig = "/etc/quadtrack/quadtrack.yaml";
constexpr const char* kUsage =
    "usage: quadtrackd [--config FILE] [--set key=value ...] [--check-config]\n"
    "                  [--log-level trace|debug|info|warn|error] [--record FILE.pcap] [--version]\n"
    "       quadtrackd --print-schema   (every config key: type, default, range, unit, doc; JSON)\n"
    "  FILE defaults to $QUADTRACK_CONFIG, then /etc/quadtrack/quadtrack.yaml;\n"
    "  QUADTRACK_SET=\"key=value;key=value\" applies before --set.\n"
    "signals:\n"
    "  SIGTERM SIGINT SIGHUP SIGQUIT SIGXCPU  land if airborne, then exit (SIGHUP stays\n"
    "                                         ignored when started under nohup)\n"
    "  SIGUSR1 SIGUSR2 SIGALRM SIGTSTP ...    ignored and logged: the flight goes on\n"
    "  SIGPIPE                                ignored: a closed log pipe does not stop it\n";

struct Args {
  std::string config;
  std::vector<std::string> sets;
  bool check_config = false;
  bool version = false;
  bool print_schema = false;
  spdlog::level::level_enum log_level = spdlog::level::info;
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
    } else if (a == "--print-schema") {
      args.print_schema = true;
    } else if (a == "--log-level") {
      std::string level, error;
      if (!value(level)) return false;
      if (!daemon::parse_log_level(level, args.log_level, error)) {
        std::cerr << "quadtrackd: " << error << "\n";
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

// One line on stderr before the logger runs (or instead of it): under
// systemd with the journald priority prefix, as the logger's lines carry.
void error_line(bool journal, const std::string& text) {
  std::cerr << (journal ? "<3>" : "") << "quadtrackd: " << text << "\n";
}

int run(const Args& args, bool journal) {
  daemon::DaemonSettings settings;
  try {
    const config::Config config = config::load_layered(args.config, args.sets);
    settings = daemon::DaemonSettings::from_config(config);
    for (const char* section : daemon::kDaemonSections) config.reject_unknown({section});
  } catch (const config::ConfigError& error) {
    error_line(journal, std::string("config error: ") + error.what());
    return config::kConfigExitCode;
  } catch (const std::exception& error) {
    // A reader that let another exception escape (a defect): still one line and
    // 78, not an abort that systemd would restart.
    error_line(journal, std::string("config error: config: ") +
                            config::detail::one_line(error.what()));
    return config::kConfigExitCode;
  }
  std::string dir_error;
  if (!daemon::FlightLog::prepare_dir(settings.flight_log, dir_error)) {
    error_line(journal, "config error: " + dir_error);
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
    error_line(journal, std::string("config error: ") + error.what());
    return config::kConfigExitCode;
  } catch (const daemon::PcapRecorderError& error) {
    error_line(journal, error.what());
    return daemon::kExitCantCreate;
  } catch (const std::exception& error) {
    spdlog::error("quadtrackd: {}", error.what());
    return daemon::kExitSoftware;
  }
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
  if (args.print_schema) {
    std::cout << config::schema_json(daemon::daemon_schema());
    return 0;
  }
  // Before the logger's thread starts: no thread may take a signal with its
  // default action (a SIGHUP or SIGPIPE would end the daemon in flight).
  block_process_signals();
  // Asynchronous (the flight thread never waits on stderr); under systemd
  // (JOURNAL_STREAM) each line carries its journald priority "<N>".
  daemon::LoggingOptions logging;
  logging.level = args.log_level;
  logging.journal = daemon::journal_from_environment();
  daemon::setup_logging(logging);
  const int code = run(args, logging.journal);
  daemon::shutdown_logging();
  return code;
}
