#include "transport.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>

namespace quadtrackctl {
namespace {

using quadtrack::daemon::OperatorRequest;

constexpr int kReplyTimeoutMs = 5000;
constexpr std::size_t kMaxReplyBytes = 1 << 20;

int remaining_ms(std::chrono::steady_clock::time_point deadline) {
  const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                        deadline - std::chrono::steady_clock::now())
                        .count();
  return left > 0 ? static_cast<int>(left) : 0;
}

// Waits until `fd` can be read: true, or false (said why) at `deadline`.
bool wait_reply(int fd, std::chrono::steady_clock::time_point deadline, const std::string& path) {
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    const int left = remaining_ms(deadline);
    const int ready = left > 0 ? ::poll(&p, 1, left) : 0;
    if (ready > 0) return true;
    if (ready < 0 && errno == EINTR) continue;
    std::fprintf(stderr, "quadtrackctl: quadtrackd did not answer within %d ms on %s\n",
                 kReplyTimeoutMs, path.c_str());
    return false;
  }
}

// The daemon served as many clients as it takes: it read nothing, so trying
// again is safe for every request (even takeoff or emergency).
constexpr int kBusy = -1;
constexpr int kBusyRetryMs = 3000;

bool is_busy_reply(const std::string& reply) {
  const auto j = nlohmann::json::parse(reply, nullptr, false);
  return j.is_object() && j.value("ok", true) == false &&
         j.value("error", "") == "too many clients";
}

// Sends one request line and reads one reply line. Returns an exit code
// (0 with `reply` filled) and prints the reason on failure.
int exchange_stream(const std::string& path, const std::string& request, std::string& reply) {
  sockaddr_un address{};
  if (path.size() >= sizeof address.sun_path) {
    std::fprintf(stderr, "quadtrackctl: socket path '%s' is too long\n", path.c_str());
    return kExitUsage;
  }
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    std::fprintf(stderr, "quadtrackctl: socket: %s\n", std::strerror(errno));
    return kExitUnavailable;
  }
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  // A blocking connect to a full backlog waits for room: bound it (EAGAIN after).
  const timeval connect_timeout{1, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &connect_timeout, sizeof connect_timeout);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int error = errno;
    ::close(fd);
    if (error == EAGAIN) return kBusy;  // the daemon's backlog is full: it is not running late
    if (error == EACCES || error == EPERM) {
      std::fprintf(stderr, "quadtrackctl: no permission to use %s (%s): are you in its group?\n",
                   path.c_str(), std::strerror(error));
      return kExitNoPermission;
    }
    std::fprintf(stderr, "quadtrackctl: quadtrackd is not running (cannot connect to %s: %s)\n",
                 path.c_str(), std::strerror(error));
    return kExitUnavailable;
  }
  std::size_t sent = 0;
  int send_error = 0;
  while (sent < request.size()) {
    const ssize_t n = ::send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      // The daemon may have answered and closed first ("too many clients"): read that.
      send_error = n < 0 ? errno : EPIPE;
      break;
    }
    sent += static_cast<std::size_t>(n);
  }
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(kReplyTimeoutMs);
  char buffer[4096];
  for (;;) {
    const auto newline = reply.find('\n');
    if (newline != std::string::npos) {
      reply.resize(newline);
      ::close(fd);
      return is_busy_reply(reply) ? kBusy : 0;
    }
    if (!wait_reply(fd, deadline, path)) {
      ::close(fd);
      return kExitUnavailable;
    }
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n < 0 && errno == EINTR) continue;
    if ((n <= 0 || reply.size() > kMaxReplyBytes) && send_error != 0) {
      std::fprintf(stderr, "quadtrackctl: cannot send to %s: %s\n", path.c_str(),
                   std::strerror(send_error));
      ::close(fd);
      return kExitUnavailable;
    }
    if (n <= 0 || reply.size() > kMaxReplyBytes) {
      std::fprintf(stderr, "quadtrackctl: quadtrackd closed the connection without a reply\n");
      ::close(fd);
      return kExitUnavailable;
    }
    reply.append(buffer, static_cast<std::size_t>(n));
  }
}

// No urgent socket to send to: an older daemon, or none running (the stream
// socket says which).
constexpr int kNoUrgentSocket = -2;

// One datagram to the urgent socket, one datagram back. Our socket is
// autobound (an abstract address), so the daemon can answer it. A local
// datagram is never lost: it is sent once (waiting while the daemon's queue
// is full), so a land or emergency is never delivered twice.
int exchange_urgent(const std::string& path, const std::string& request, std::string& reply) {
  sockaddr_un address{};
  if (path.size() >= sizeof address.sun_path) return kNoUrgentSocket;
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return kNoUrgentSocket;
  sockaddr_un self{};
  self.sun_family = AF_UNIX;
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&self), sizeof(sa_family_t)) != 0 ||
      ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int error = errno;
    ::close(fd);
    if (error == EACCES || error == EPERM) {
      std::fprintf(stderr, "quadtrackctl: no permission to use %s (%s): are you in its group?\n",
                   path.c_str(), std::strerror(error));
      return kExitNoPermission;
    }
    return kNoUrgentSocket;  // ENOENT, ECONNREFUSED (a stale file): ask the stream socket
  }
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(kReplyTimeoutMs);
  for (;;) {
    const ssize_t n = ::send(fd, request.data(), request.size(), MSG_DONTWAIT | MSG_NOSIGNAL);
    if (n == static_cast<ssize_t>(request.size())) break;
    const int error = n < 0 ? errno : EMSGSIZE;
    if (error == EINTR) continue;
    pollfd p{fd, POLLOUT, 0};
    if ((error == EAGAIN || error == EWOULDBLOCK) && remaining_ms(deadline) > 0) {
      ::poll(&p, 1, std::min(remaining_ms(deadline), 50));  // the daemon's queue is full: wait
      continue;
    }
    ::close(fd);
    if (error == ECONNREFUSED) return kNoUrgentSocket;
    std::fprintf(stderr, "quadtrackctl: cannot send to %s: %s\n", path.c_str(),
                 std::strerror(error));
    return kExitUnavailable;
  }
  char buffer[65536];
  for (;;) {
    if (!wait_reply(fd, deadline, path)) {
      ::close(fd);
      return kExitUnavailable;
    }
    const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
    if (n < 0 && errno == EINTR) continue;
    ::close(fd);
    if (n <= 0) {
      std::fprintf(stderr, "quadtrackctl: no reply from quadtrackd on %s: %s\n", path.c_str(),
                   n < 0 ? std::strerror(errno) : "empty datagram");
      return kExitUnavailable;
    }
    reply.assign(buffer, static_cast<std::size_t>(n));
    while (!reply.empty() && (reply.back() == '\n' || reply.back() == '\r')) reply.pop_back();
    return 0;
  }
}

}  // namespace

int exchange(const std::string& socket, const OperatorRequest& request, std::string& reply) {
  const std::string line = quadtrack::daemon::format_request(request);
  if (quadtrack::daemon::is_urgent(request.command)) {
    const int rc = exchange_urgent(quadtrack::daemon::urgent_socket_path(socket), line, reply);
    if (rc != kNoUrgentSocket) return rc;
    reply.clear();
  }
  // Busy (a flood of connections, or other operators): retry for a bounded time.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(kBusyRetryMs);
  int rc = kBusy;
  for (int pause_ms = 10;; pause_ms = std::min(pause_ms * 2, 200)) {
    reply.clear();
    rc = exchange_stream(socket, line, reply);
    if (rc != kBusy || std::chrono::steady_clock::now() >= give_up) break;
    ::usleep(static_cast<useconds_t>(pause_ms) * 1000);
  }
  if (rc == kBusy) {
    std::fprintf(stderr, "quadtrackctl: quadtrackd is busy (too many clients) on %s for %d ms\n",
                 socket.c_str(), kBusyRetryMs);
    return kExitUnavailable;
  }
  return rc;
}

}  // namespace quadtrackctl
