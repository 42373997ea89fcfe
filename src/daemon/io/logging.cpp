#include "quadtrack/daemon/io/logging.hpp"

#include <spdlog/async.h>
#include <spdlog/pattern_formatter.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <array>
#include <cstdlib>

#include "quadtrack/common/thread_name.hpp"

namespace quadtrack::daemon {
namespace {

// sd-daemon(3) priorities: emerg 0 ... debug 7.
class JournalPriorityFlag final : public spdlog::custom_flag_formatter {
 public:
  void format(const spdlog::details::log_msg& msg, const std::tm&,
              spdlog::memory_buf_t& dest) override {
    static constexpr std::array<const char*, 7> kPrefix = {"<7>", "<7>", "<6>", "<4>",
                                                           "<3>", "<2>", "<6>"};
    const auto index = static_cast<std::size_t>(msg.level);
    const char* prefix = index < kPrefix.size() ? kPrefix[index] : "<6>";
    dest.append(prefix, prefix + 3);
  }
  std::unique_ptr<custom_flag_formatter> clone() const override {
    return std::make_unique<JournalPriorityFlag>();
  }
};

}  // namespace

bool parse_log_level(std::string_view text, spdlog::level::level_enum& level, std::string& error) {
  struct Name {
    std::string_view name;
    spdlog::level::level_enum level;
  };
  static constexpr std::array<Name, 5> kNames = {{{"trace", spdlog::level::trace},
                                                  {"debug", spdlog::level::debug},
                                                  {"info", spdlog::level::info},
                                                  {"warn", spdlog::level::warn},
                                                  {"error", spdlog::level::err}}};
  for (const auto& n : kNames) {
    if (n.name == text) {
      level = n.level;
      return true;
    }
  }
  error = "--log-level: '" + std::string(text) + "' is not one of trace, debug, info, warn, error";
  return false;
}

bool journal_from_environment() {
  const char* stream = std::getenv("JOURNAL_STREAM");
  return stream != nullptr && stream[0] != '\0';
}

std::unique_ptr<spdlog::formatter> make_log_formatter(bool journal) {
  auto formatter = std::make_unique<spdlog::pattern_formatter>();
  if (journal) {
    formatter->add_flag<JournalPriorityFlag>('*').set_pattern("%*%v");
  } else {
    formatter->set_pattern("%Y-%m-%d %H:%M:%S.%e [%l] %v");
  }
  return formatter;
}

void setup_logging(const LoggingOptions& options) {
  spdlog::init_thread_pool(options.queue_messages, 1, [] { name_this_thread("qt-log"); });
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_mt>();
  auto logger = std::make_shared<spdlog::async_logger>(
      "quadtrackd", sink, spdlog::thread_pool(), spdlog::async_overflow_policy::overrun_oldest);
  logger->set_formatter(make_log_formatter(options.journal));
  logger->set_level(options.level);
  logger->flush_on(spdlog::level::warn);
  spdlog::set_default_logger(logger);
}

void shutdown_logging() {
  if (auto logger = spdlog::default_logger()) logger->flush();
  spdlog::shutdown();
}

RateLimitedWarning::RateLimitedWarning(Duration interval, std::shared_ptr<spdlog::logger> logger)
    : interval_(interval), logger_(std::move(logger)) {}

bool RateLimitedWarning::due(TimePoint now) noexcept {
  if (logged_once_ && now - last_ < interval_) {
    ++suppressed_;
    ++suppressed_total_;
    return false;
  }
  suppressed_reported_ = suppressed_;
  suppressed_ = 0;
  since_ = logged_once_ ? last_ : now;
  last_ = now;
  logged_once_ = true;
  return true;
}

void RateLimitedWarning::emit(std::string_view text) {
  spdlog::logger* logger = logger_ != nullptr ? logger_.get() : spdlog::default_logger_raw();
  if (logger == nullptr) return;
  if (suppressed_reported_ == 0) {
    logger->warn("{}", text);
  } else {
    logger->warn("{} ({} more suppressed in {:.1f} s)", text, suppressed_reported_,
                 seconds_since(since_, last_));
  }
}

}  // namespace quadtrack::daemon
