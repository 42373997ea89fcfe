// A byte-level VRPN peer for protocol tests: a TCP socket that records what
// it receives and writes what the test encodes with the codec, so that the
// client and the server can each be checked against exact wire behaviour.
#pragma once

#include <asio/ip/tcp.hpp>
#include <asio/ip/udp.hpp>
#include <asio/write.hpp>
#include <memory>
#include <string>
#include <vector>

#include "quadtrack/mocap/vrpn_cookie.hpp"
#include "quadtrack/mocap/vrpn_decoder.hpp"
#include "quadtrack/mocap/vrpn_encoder.hpp"
#include "quadtrack/mocap/vrpn_stream.hpp"
#include "quadtrack/mocap/wall_time.hpp"

namespace raw {

namespace vrpn = quadtrack::mocap::vrpn;

// One decoded message, copied out of the decoder's views.
struct Message {
  vrpn::MessageKind kind = vrpn::MessageKind::kOther;
  vrpn::MessageHeader header;
  std::string sender;  // the peer's name for header.sender
  std::string type;
  std::string name;  // descriptions: the name defined; UDP description: the host
  std::int32_t id = 0;
  std::vector<std::uint8_t> payload;
};

// Decodes a whole recorded TCP stream (cookie first).
inline std::vector<Message> decode_stream(const std::vector<std::uint8_t>& bytes) {
  vrpn::LinkDecoder decoder;
  vrpn::StreamReader stream(decoder);
  std::vector<Message> messages;
  std::span<const std::uint8_t> rest(bytes);
  while (!rest.empty()) {
    const std::size_t taken = stream.feed(rest);
    rest = rest.subspan(taken);
    for (vrpn::Decoded d;;) {
      const auto status = stream.next(d);
      if (status == vrpn::ReadStatus::kEnd || status == vrpn::ReadStatus::kFatal) break;
      if (status != vrpn::ReadStatus::kMessage) continue;
      Message m;
      m.kind = d.kind;
      m.header = d.header;
      m.sender = std::string(d.sender);
      m.type = std::string(d.type);
      m.payload.assign(d.payload.begin(), d.payload.end());
      if (const auto* n = std::get_if<vrpn::NameDescription>(&d.body)) {
        m.name = std::string(n->name);
        m.id = n->id;
      } else if (const auto* u = std::get_if<vrpn::UdpDescription>(&d.body)) {
        m.name = std::string(u->host);
        m.id = u->port;
      }
      messages.push_back(m);
    }
    if (taken == 0) break;
  }
  return messages;
}

class TcpPeer {
 public:
  explicit TcpPeer(asio::ip::tcp::socket socket) : socket_(std::move(socket)) {}

  void start_reading() {
    socket_.async_read_some(asio::buffer(buffer_), [this](asio::error_code error, std::size_t n) {
      if (error) {
        closed_ = true;
        return;
      }
      received_.insert(received_.end(), buffer_.begin(), buffer_.begin() + n);
      start_reading();
    });
  }

  void send(std::span<const std::uint8_t> bytes) {
    asio::error_code error;
    asio::write(socket_, asio::buffer(bytes.data(), bytes.size()), error);
  }
  void send_cookie(std::string_view magic = vrpn::kCookieMagic) {
    vrpn::Cookie cookie = vrpn::make_cookie();
    std::copy(magic.begin(), magic.end(), cookie.begin());
    send(cookie);
  }
  // Encodes with the peer's own names and sends at once.
  template <typename Write>
  void send_messages(Write&& write) {
    std::vector<std::uint8_t> buffer(8192);
    vrpn::MessageWriter writer(buffer);
    write(writer);
    send(writer.data());
  }

  vrpn::LinkEncoder& encoder() { return encoder_; }
  const std::vector<std::uint8_t>& received() const { return received_; }
  std::vector<Message> messages() const { return decode_stream(received_); }
  bool closed() const { return closed_; }
  asio::ip::tcp::socket& socket() { return socket_; }
  void close() {
    asio::error_code ignored;
    socket_.close(ignored);
  }

 private:
  asio::ip::tcp::socket socket_;
  std::array<std::uint8_t, 4096> buffer_{};
  std::vector<std::uint8_t> received_;
  vrpn::LinkEncoder encoder_;
  bool closed_ = false;
};

inline std::size_t count(const std::vector<Message>& messages, vrpn::MessageKind kind) {
  std::size_t n = 0;
  for (const auto& m : messages) n += m.kind == kind ? 1 : 0;
  return n;
}

}  // namespace raw
