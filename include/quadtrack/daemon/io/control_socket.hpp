// The operator control socket of quadtrackd: a Unix stream socket (mode
// 0660) on the service thread's io_context, one JSON request per line, one
// reply line per request (control_protocol.hpp). Each client has a line
// limit, an idle timeout, and one request in flight; malformed, oversized or
// unknown requests get an error reply (so does a partial line ended by end of
// stream); the idle timeout runs from the connection or the last reply and is
// not extended by reads, so a client trickling a request in a byte at a time
// is closed like a silent one, and once a request has begun it must end
// within the (shorter) request timeout. At max_clients a new connection
// evicts the oldest idle client (connected, nothing sent, never served); if
// there is none it gets {"ok":false,"error":"too many clients"} and is
// closed. A client that has been answered keeps its slot. Nothing a client sends can crash the
// server or stall it or the other clients.
//
// Beside it, the urgent socket (urgent_socket_path(): "<path>.urgent", a
// Unix datagram socket, mode 0660) takes `land` and `emergency` only, one
// request per datagram, the reply sent back to the sender's address. It has
// no connections, so no number of stream clients can lock the operator out
// of the emergency stop (issue 25); quadtrackctl uses it for both.
//
// Wiring (daemon-core): on the service thread,
//   ControlSocket socket(service_io, ControlSocketSettings::from_config(cfg), handler);
//   socket.start();   // after config validation; throws ControlSocketError naming the path
// handler(request) runs on that thread for every well-formed request and
// returns the reply line (reply_ok / reply_error / reply_ok(status)); an
// exception from it becomes {"ok":false,"error":"internal error"}.
// stop() (on that thread, or with the io_context stopped) closes everything
// and removes the socket file; the destructor does the same.
#pragma once

#include <asio/io_context.hpp>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "quadtrack/daemon/io/control_protocol.hpp"
#include "quadtrack/daemon/io/control_socket_schema.hpp"

namespace quadtrack::config {
class Config;
}

namespace quadtrack::daemon {

struct ControlSocketSettings {
  // Defaults and ranges: daemon/io/control_socket_schema.hpp.
  std::string path{kControlSocketSchema.text("socket")};
  int max_clients = kControlSocketSchema.integer("control.max_clients");
  // Each request must be complete (and its reply read) within this of
  // connecting or of the previous reply.
  double idle_timeout_s = kControlSocketSchema.number("control.idle_timeout_s");
  // A request begun (its first byte read) must be complete within this (and
  // the idle timeout).
  double request_timeout_s = kControlSocketSchema.number("control.request_timeout_s");

  // Reads and validates daemon.socket and daemon.control.*; throws
  // config::ConfigError naming the key.
  static ControlSocketSettings from_config(const config::Config& config);
};

using ControlHandler = std::function<std::string(const OperatorRequest&)>;

// start() failures: path too long, another daemon listening, not a socket, bind/listen errors.
class ControlSocketError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ControlSocketCounters {
  std::uint64_t accepted = 0;      // connections served
  std::uint64_t refused = 0;       // connections over max_clients
  std::uint64_t requests = 0;      // well-formed requests handed to the handler
  std::uint64_t bad_requests = 0;  // malformed / unknown / cut by end of stream: an error reply
  std::uint64_t oversized = 0;     // lines over kMaxRequestBytes (answered, then closed)
  std::uint64_t idle_closed = 0;   // clients closed by the idle (slow-client) timeout
  std::uint64_t evicted = 0;       // idle never-served clients closed to make room for a new one
  std::uint64_t handler_errors = 0;
  std::uint64_t urgent_requests = 0;  // land/emergency datagrams handed to the handler
  std::uint64_t urgent_refused = 0;   // datagrams refused (malformed, another command)
};

namespace detail {
class ControlServer;
}

class ControlSocket {
 public:
  ControlSocket(asio::io_context& io, ControlSocketSettings settings, ControlHandler handler);
  ~ControlSocket();
  ControlSocket(const ControlSocket&) = delete;
  ControlSocket& operator=(const ControlSocket&) = delete;

  // Removes a stale socket file (a socket nobody accepts on), binds, sets
  // mode 0660, listens and starts accepting. Refuses (ControlSocketError) if
  // a daemon already answers on the path or the path is not a socket.
  void start();
  void stop();

  const std::string& path() const;
  std::string urgent_path() const;
  std::size_t clients() const;             // connected now (any thread)
  ControlSocketCounters counters() const;  // any thread

 private:
  std::shared_ptr<detail::ControlServer> server_;
};

}  // namespace quadtrack::daemon
