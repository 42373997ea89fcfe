#include "quadtrack/daemon/io/systemd_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdlib>
#include <cstring>

namespace quadtrack::daemon {

SystemdNotifier::SystemdNotifier() {
  const char* socket = std::getenv("NOTIFY_SOCKET");
  enabled_ = socket != nullptr && socket[0] != '\0';
  std::uint64_t usec = 0;
  if (::sd_watchdog_enabled(0, &usec) > 0 && usec > 0)
    watchdog_interval_ = std::chrono::microseconds(usec / 2);
}

bool SystemdNotifier::notify(const char* message) noexcept {
  if (!enabled_) return false;
  return ::sd_notify(0, message) > 0;
}

bool SystemdNotifier::ready() noexcept { return notify("READY=1"); }
bool SystemdNotifier::stopping() noexcept { return notify("STOPPING=1"); }
bool SystemdNotifier::watchdog() noexcept { return notify("WATCHDOG=1"); }

bool SystemdNotifier::status(const char* line) noexcept {
  char message[512] = "STATUS=";
  const std::size_t prefix = std::strlen(message);
  std::size_t i = 0;
  for (; line != nullptr && line[i] != '\0' && prefix + i + 1 < sizeof message; ++i)
    message[prefix + i] = line[i] == '\n' ? ' ' : line[i];
  message[prefix + i] = '\0';
  return notify(message);
}

bool SystemdNotifier::watchdog_if_progress(std::uint64_t progress) noexcept {
  const bool moved = !has_progress_ || progress != last_progress_;
  has_progress_ = true;
  last_progress_ = progress;
  return moved && watchdog();
}

}  // namespace quadtrack::daemon
