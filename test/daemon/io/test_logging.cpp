#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <catch2/catch.hpp>
#include <sstream>

#include "quadtrack/daemon/io/logging.hpp"

using namespace quadtrack;
using namespace quadtrack::daemon;
using namespace std::chrono_literals;

namespace {

std::shared_ptr<spdlog::logger> string_logger(std::ostringstream& out, bool journal) {
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(out);
  auto logger = std::make_shared<spdlog::logger>("test", sink);
  logger->set_formatter(make_log_formatter(journal));
  logger->set_level(spdlog::level::trace);
  return logger;
}

}  // namespace

TEST_CASE("logging: --log-level values") {
  spdlog::level::level_enum level = spdlog::level::off;
  std::string error;
  CHECK(parse_log_level("trace", level, error));
  CHECK(level == spdlog::level::trace);
  CHECK(parse_log_level("debug", level, error));
  CHECK(level == spdlog::level::debug);
  CHECK(parse_log_level("info", level, error));
  CHECK(level == spdlog::level::info);
  CHECK(parse_log_level("warn", level, error));
  CHECK(level == spdlog::level::warn);
  CHECK(parse_log_level("error", level, error));
  CHECK(level == spdlog::level::err);
  for (const char* bad : {"", "INFO", "warning", "err", "verbose", "info "}) {
    INFO(bad);
    error.clear();
    CHECK_FALSE(parse_log_level(bad, level, error));
    CHECK(error.find("--log-level") != std::string::npos);
    CHECK(error.find("trace, debug, info, warn, error") != std::string::npos);
  }
}

TEST_CASE("logging: journald priority prefixes under systemd - timestamps otherwise") {
  std::ostringstream journal;
  auto j = string_logger(journal, true);
  j->debug("d");
  j->info("i");
  j->warn("w");
  j->error("e");
  j->critical("c");
  CHECK(journal.str() == "<7>d\n<6>i\n<4>w\n<3>e\n<2>c\n");

  std::ostringstream plain;
  auto p = string_logger(plain, false);
  p->warn("mocap stale");
  CHECK(plain.str().find("[warning] mocap stale") != std::string::npos);
  CHECK(plain.str().rfind("20", 0) == 0);  // a date first
}

TEST_CASE("logging: a rate-limited warning says how many it suppressed") {
  std::ostringstream out;
  auto logger = string_logger(out, true);
  RateLimitedWarning warning(std::chrono::seconds(2), logger);
  const TimePoint t0{};  // a virtual clock
  CHECK(warning.warn(t0, "no report for tracker {} sensor {}", "drone1", 0));
  int logged = 0;
  for (int i = 1; i <= 300; ++i) {  // 100 Hz for 3 s
    if (warning.warn(t0 + std::chrono::milliseconds(10 * i), "no report for tracker {} sensor {}",
                     "drone1", 0))
      ++logged;
  }
  CHECK(logged == 1);  // at t = 2 s
  CHECK(warning.suppressed_total() == 299);
  const std::string text = out.str();
  CHECK(text.find("<4>no report for tracker drone1 sensor 0\n") == 0);
  CHECK(text.find("<4>no report for tracker drone1 sensor 0 (199 more suppressed in 2.0 s)\n") !=
        std::string::npos);
}

TEST_CASE("logging: the async logger is installed and flushed") {
  LoggingOptions options;
  options.level = spdlog::level::warn;
  setup_logging(options);
  CHECK(spdlog::default_logger()->name() == "quadtrackd");
  CHECK(spdlog::default_logger()->level() == spdlog::level::warn);
  spdlog::info("not shown");
  shutdown_logging();
  // Later tests log through a fresh synchronous default logger.
  spdlog::set_default_logger(spdlog::stderr_color_mt("after"));
}
