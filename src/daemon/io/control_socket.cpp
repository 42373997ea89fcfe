#include "quadtrack/daemon/io/control_socket.hpp"

#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <asio/local/datagram_protocol.hpp>
#include <asio/local/stream_protocol.hpp>
#include <asio/steady_timer.hpp>
#include <asio/write.hpp>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <set>
#include <string_view>

#include "quadtrack/config/config.hpp"

namespace quadtrack::daemon {

using asio::local::datagram_protocol;
using asio::local::stream_protocol;

namespace {
// The urgent socket is bound under this name, given its mode, then renamed
// into place: no sender ever sees it with the umask's mode.
constexpr const char* kUrgentTemporarySuffix = ".urgent~";
}  // namespace

ControlSocketSettings ControlSocketSettings::from_config(const config::Config& config) {
  const config::SchemaReader r(config, kControlSocketSchema, "daemon");
  ControlSocketSettings s;
  s.path = r.text("socket");
  static_assert(kMaxControlSocketPath + std::string_view(kUrgentTemporarySuffix).size() ==
                sizeof(sockaddr_un::sun_path) - 1);
  if (s.path.empty()) throw config::ConfigError(r.key("socket"), "must name a path");
  if (s.path.size() > kMaxControlSocketPath) {
    throw config::ConfigError(r.key("socket"),
                              "'" + s.path + "' is " + std::to_string(s.path.size()) +
                                  " bytes, at most " + std::to_string(kMaxControlSocketPath) +
                                  " (a Unix socket path allows 107, and the urgent socket beside "
                                  "it needs 8 more)");
  }
  s.max_clients = r.integer("control.max_clients");
  s.idle_timeout_s = r.number("control.idle_timeout_s");
  s.request_timeout_s = r.number("control.request_timeout_s");
  return s;
}

namespace detail {

class ControlClient;

class ControlServer : public std::enable_shared_from_this<ControlServer> {
 public:
  ControlServer(asio::io_context& io, ControlSocketSettings settings, ControlHandler handler)
      : io_(io),
        settings_(std::move(settings)),
        handler_(std::move(handler)),
        acceptor_(io),
        urgent_(io),
        retry_timer_(io) {}

  void start();
  void stop();
  void remove(ControlClient* client);
  std::string handle(std::string_view line);

  asio::io_context& io_;
  const ControlSocketSettings settings_;
  ControlHandler handler_;
  stream_protocol::acceptor acceptor_;
  datagram_protocol::socket urgent_;
  asio::steady_timer retry_timer_;
  std::set<std::shared_ptr<ControlClient>> clients_;
  std::atomic<std::size_t> client_count_{0};
  bool running_ = false;
  bool bound_ = false;
  bool urgent_bound_ = false;

  std::atomic<std::uint64_t> accepted_{0}, refused_{0}, requests_{0}, bad_requests_{0},
      oversized_{0}, idle_closed_{0}, evicted_{0}, handler_errors_{0}, urgent_requests_{0},
      urgent_refused_{0};

 private:
  void accept_next();
  void refuse(stream_protocol::socket socket);
  bool evict_oldest_idle();
  void start_urgent();
  void receive_urgent();
  void answer_urgent(std::size_t size);

  // One datagram: a request line of kMaxRequestBytes plus "\r\n", and one
  // byte more to tell a datagram that was too long.
  std::array<char, kMaxRequestBytes + 3> urgent_buffer_{};
  datagram_protocol::endpoint urgent_sender_;
  std::string urgent_reply_;
};

// One connection: read a line, answer it, read the next. One request in
// flight per client, so a client that does not read its replies stalls only
// itself (until the idle timeout closes it).
class ControlClient : public std::enable_shared_from_this<ControlClient> {
 public:
  ControlClient(std::shared_ptr<ControlServer> server, stream_protocol::socket socket)
      : server_(std::move(server)), socket_(std::move(socket)), timer_(server_->io_) {}

  void start() {
    touch();
    watch_idle();
    next();
  }

  // Connected, never served, no request begun: what the server may evict
  // when it is full. A client that has had a reply keeps its slot (an
  // operator's open connection is not given up to a flood).
  bool evictable() const { return !closed_ && !served_ && used_ == 0 && !writing_; }
  std::chrono::steady_clock::time_point idle_since() const { return idle_since_; }

  void close() {
    if (closed_) return;
    closed_ = true;
    asio::error_code ignored;
    socket_.shutdown(stream_protocol::socket::shutdown_both, ignored);
    socket_.close(ignored);
    timer_.cancel();
    server_->remove(this);  // may drop the server's reference: callers hold their own
  }

 private:
  // A line of kMaxRequestBytes plus "\r\n" fits; anything longer is refused.
  static constexpr std::size_t kBufferBytes = kMaxRequestBytes + 2;

  // The deadline for the next complete request: set on connect and after each
  // reply, never by a read, so a slow client (a byte at a time) cannot hold a
  // slot longer than a silent one.
  void touch() {
    idle_since_ = std::chrono::steady_clock::now();
    deadline_ = idle_since_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                  std::chrono::duration<double>(server_->settings_.idle_timeout_s));
  }

  // The first bytes of a request: the rest must follow within the request
  // timeout (a half request cannot hold a slot for the whole idle timeout).
  void begin_request() {
    const auto limit = std::chrono::steady_clock::now() +
                       std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                           std::chrono::duration<double>(server_->settings_.request_timeout_s));
    if (limit < deadline_) {
      deadline_ = limit;
      watch_idle();  // re-arms the timer for the earlier deadline
    }
  }

  void watch_idle() {
    timer_.expires_at(deadline_);
    timer_.async_wait([self = shared_from_this()](asio::error_code error) {
      if (error || self->closed_) return;
      if (std::chrono::steady_clock::now() >= self->deadline_) {
        ++self->server_->idle_closed_;
        self->close();
        return;
      }
      self->watch_idle();  // there was activity: wait for the new deadline
    });
  }

  // Answers the next complete line in the buffer, or reads more.
  void next() {
    if (closed_) return;
    const std::string_view buffered(buffer_.data(), used_);
    const auto newline = buffered.find('\n');
    if (newline == std::string_view::npos) {
      if (used_ == buffer_.size()) {
        answer_and_close_oversized();
        return;
      }
      read();
      return;
    }
    std::string_view line = buffered.substr(0, newline);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line.size() > kMaxRequestBytes) {
      answer_and_close_oversized();
      return;
    }
    reply_ = server_->handle(line);
    consume(newline + 1);
    write(false);
  }

  void consume(std::size_t n) {
    std::memmove(buffer_.data(), buffer_.data() + n, used_ - n);
    used_ -= n;
  }

  void answer_and_close_oversized() {
    ++server_->oversized_;
    reply_ =
        reply_error("request line too long (limit " + std::to_string(kMaxRequestBytes) + " bytes)");
    used_ = 0;
    write(true);
  }

  void answer_and_close_incomplete() {
    ++server_->bad_requests_;
    reply_ = reply_error("incomplete request: end of stream before the newline");
    used_ = 0;
    write(true);
  }

  void read() {
    socket_.async_read_some(asio::buffer(buffer_.data() + used_, buffer_.size() - used_),
                            [self = shared_from_this()](asio::error_code error, std::size_t n) {
                              if (self->closed_) return;
                              if (error) {
                                // End of stream after part of a line: answer it (the
                                // client may still read after shutting down its side).
                                if (error == asio::error::eof && self->used_ > 0) {
                                  self->answer_and_close_incomplete();
                                  return;
                                }
                                self->close();  // reset, or a clean end: the client is gone
                                return;
                              }
                              // No touch(): a request must be complete within the
                              // timeout however slowly it trickles in.
                              if (self->used_ == 0 && n > 0) self->begin_request();
                              self->used_ += n;
                              self->next();
                            });
  }

  void write(bool close_after) {
    writing_ = true;
    asio::async_write(
        socket_, asio::buffer(reply_),
        [self = shared_from_this(), close_after](asio::error_code error, std::size_t) {
          self->writing_ = false;
          if (self->closed_) return;
          if (error || close_after) {
            self->close();
            return;
          }
          self->served_ = true;
          self->touch();
          self->next();
        });
  }

  std::shared_ptr<ControlServer> server_;
  stream_protocol::socket socket_;
  asio::steady_timer timer_;
  std::chrono::steady_clock::time_point deadline_{};
  std::chrono::steady_clock::time_point idle_since_{};
  std::array<char, kBufferBytes> buffer_{};
  std::size_t used_ = 0;
  std::string reply_;
  bool writing_ = false;
  bool served_ = false;  // a reply was written: no longer evictable
  bool closed_ = false;
};

namespace {

// True if something accepts connections on `path` (another daemon is running).
bool someone_listens(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return false;
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  std::memcpy(address.sun_path, path.c_str(), path.size() + 1);
  const int rc = ::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address);
  const int error = errno;
  ::close(fd);
  // EAGAIN: a listener whose backlog is full is still a listener.
  return rc == 0 || error == EAGAIN;
}

}  // namespace

void ControlServer::start() {
  if (running_) return;
  const std::string& path = settings_.path;
  if (path.empty() || path.size() >= sizeof(sockaddr_un::sun_path))
    throw ControlSocketError("control socket '" + path + "': path empty or too long");
  struct stat info {};
  if (::lstat(path.c_str(), &info) == 0) {
    if (!S_ISSOCK(info.st_mode))
      throw ControlSocketError("control socket '" + path + "' exists and is not a socket");
    if (someone_listens(path))
      throw ControlSocketError("control socket '" + path +
                               "' is in use: is another quadtrackd running?");
    ::unlink(path.c_str());  // stale: left by a daemon that did not exit cleanly
  }
  asio::error_code error;
  acceptor_.open(stream_protocol(), error);
  if (!error) acceptor_.bind(stream_protocol::endpoint(path), error);
  if (error)
    throw ControlSocketError("control socket '" + path + "': cannot bind: " + error.message());
  bound_ = true;
  // Before listen(): no client can connect while the mode is still the umask's.
  if (::chmod(path.c_str(), 0660) != 0) {
    const std::string why = std::strerror(errno);
    stop();
    throw ControlSocketError("control socket '" + path + "': cannot set mode 0660: " + why);
  }
  acceptor_.listen(settings_.max_clients * 2 + 4, error);
  if (error) {
    stop();
    throw ControlSocketError("control socket '" + path + "': cannot listen: " + error.message());
  }
  try {
    start_urgent();
  } catch (...) {
    stop();
    throw;
  }
  running_ = true;
  accept_next();
  receive_urgent();
}

void ControlServer::start_urgent() {
  const std::string path = urgent_socket_path(settings_.path);
  const std::string temporary = settings_.path + kUrgentTemporarySuffix;
  for (const std::string& p : {path, temporary}) {
    struct stat info {};
    if (::lstat(p.c_str(), &info) == 0) {
      if (!S_ISSOCK(info.st_mode))
        throw ControlSocketError("urgent socket '" + p + "' exists and is not a socket");
      ::unlink(p.c_str());  // stale: the stream socket's check found no daemon running
    }
  }
  asio::error_code error;
  urgent_.open(datagram_protocol(), error);
  if (!error) urgent_.bind(datagram_protocol::endpoint(temporary), error);
  if (error)
    throw ControlSocketError("urgent socket '" + temporary + "': cannot bind: " + error.message());
  if (::chmod(temporary.c_str(), 0660) != 0 || ::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(temporary.c_str());
    throw ControlSocketError("urgent socket '" + path + "': cannot set mode 0660: " + why);
  }
  urgent_bound_ = true;
  urgent_.non_blocking(true, error);  // replies never wait on a client's full queue
}

void ControlServer::receive_urgent() {
  urgent_.async_receive_from(asio::buffer(urgent_buffer_), urgent_sender_,
                             [self = shared_from_this()](asio::error_code error, std::size_t n) {
                               if (!self->running_ || error == asio::error::operation_aborted)
                                 return;
                               if (!self->urgent_.is_open()) return;
                               if (!error) self->answer_urgent(n);
                               self->receive_urgent();
                             });
}

void ControlServer::answer_urgent(std::size_t size) {
  std::string_view line(urgent_buffer_.data(), size);
  const ParseResult parsed = size == urgent_buffer_.size()
                                 ? ParseResult{false, {}, "request line too long"}
                                 : parse_request(line);
  if (!parsed.ok) {
    ++urgent_refused_;
    urgent_reply_ = reply_error(parsed.error);
  } else if (!is_urgent(parsed.request.command)) {
    ++urgent_refused_;
    urgent_reply_ = reply_error("the urgent socket takes land and emergency only");
  } else {
    ++urgent_requests_;
    urgent_reply_ = handle(line);
  }
  // A sender without an address (not bound) cannot be answered; its request still counts.
  if (urgent_sender_.size() <= sizeof(sa_family_t)) return;
  asio::error_code ignored;
  urgent_.send_to(asio::buffer(urgent_reply_), urgent_sender_, 0, ignored);
}

void ControlServer::stop() {
  running_ = false;
  asio::error_code ignored;
  acceptor_.close(ignored);
  retry_timer_.cancel();
  urgent_.close(ignored);
  const auto clients = clients_;  // close() removes each from clients_
  for (const auto& client : clients) client->close();
  if (bound_) ::unlink(settings_.path.c_str());
  if (urgent_bound_) ::unlink(urgent_socket_path(settings_.path).c_str());
  bound_ = false;
  urgent_bound_ = false;
}

void ControlServer::remove(ControlClient* client) {
  for (auto it = clients_.begin(); it != clients_.end(); ++it) {
    if (it->get() == client) {
      clients_.erase(it);
      break;
    }
  }
  client_count_.store(clients_.size(), std::memory_order_relaxed);
}

void ControlServer::accept_next() {
  acceptor_.async_accept(
      [self = shared_from_this()](asio::error_code error, stream_protocol::socket socket) {
        if (!self->running_) return;
        if (error) {
          if (error == asio::error::operation_aborted) return;
          // E.g. out of file descriptors: try again shortly instead of spinning.
          self->retry_timer_.expires_after(std::chrono::milliseconds(100));
          self->retry_timer_.async_wait([self](asio::error_code e) {
            if (!e && self->running_) self->accept_next();
          });
          return;
        }
        const auto full = [&] {
          return self->clients_.size() >= static_cast<std::size_t>(self->settings_.max_clients);
        };
        if (full() && !self->evict_oldest_idle()) {
          self->refuse(std::move(socket));
        } else {
          ++self->accepted_;
          auto client = std::make_shared<ControlClient>(self, std::move(socket));
          self->clients_.insert(client);
          self->client_count_.store(self->clients_.size(), std::memory_order_relaxed);
          client->start();
        }
        self->accept_next();
      });
}

// Makes room for a new connection: closes the oldest client that has sent
// nothing and was never served (none mid-request, none an operator is using,
// is closed for another). False if there is none.
bool ControlServer::evict_oldest_idle() {
  std::shared_ptr<ControlClient> oldest;
  for (const auto& client : clients_) {
    if (client->evictable() && (!oldest || client->idle_since() < oldest->idle_since()))
      oldest = client;
  }
  if (!oldest) return false;
  ++evicted_;
  oldest->close();
  return true;
}

void ControlServer::refuse(stream_protocol::socket socket) {
  ++refused_;
  static constexpr std::string_view kReply = "{\"ok\":false,\"error\":\"too many clients\"}\n";
  asio::error_code ignored;
  socket.non_blocking(true, ignored);  // best effort: never wait on a client we refuse
  socket.write_some(asio::buffer(kReply.data(), kReply.size()), ignored);
  socket.shutdown(stream_protocol::socket::shutdown_both, ignored);
  socket.close(ignored);
}

std::string ControlServer::handle(std::string_view line) {
  const ParseResult parsed = parse_request(line);
  if (!parsed.ok) {
    ++bad_requests_;
    return reply_error(parsed.error);
  }
  ++requests_;
  try {
    std::string reply = handler_ ? handler_(parsed.request) : reply_error("no handler");
    if (reply.empty() || reply.back() != '\n') reply += '\n';
    return reply;
  } catch (...) {
    ++handler_errors_;
    return reply_error("internal error");
  }
}

}  // namespace detail

ControlSocket::ControlSocket(asio::io_context& io, ControlSocketSettings settings,
                             ControlHandler handler)
    : server_(
          std::make_shared<detail::ControlServer>(io, std::move(settings), std::move(handler))) {}

ControlSocket::~ControlSocket() { server_->stop(); }

void ControlSocket::start() { server_->start(); }
void ControlSocket::stop() { server_->stop(); }
const std::string& ControlSocket::path() const { return server_->settings_.path; }
std::string ControlSocket::urgent_path() const {
  return urgent_socket_path(server_->settings_.path);
}
std::size_t ControlSocket::clients() const {
  return server_->client_count_.load(std::memory_order_relaxed);
}

ControlSocketCounters ControlSocket::counters() const {
  ControlSocketCounters c;
  c.accepted = server_->accepted_.load();
  c.refused = server_->refused_.load();
  c.requests = server_->requests_.load();
  c.bad_requests = server_->bad_requests_.load();
  c.oversized = server_->oversized_.load();
  c.idle_closed = server_->idle_closed_.load();
  c.evicted = server_->evicted_.load();
  c.handler_errors = server_->handler_errors_.load();
  c.urgent_requests = server_->urgent_requests_.load();
  c.urgent_refused = server_->urgent_refused_.load();
  return c;
}

}  // namespace quadtrack::daemon
