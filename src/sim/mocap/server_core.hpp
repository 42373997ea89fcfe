// Internals of VrpnServer. Each link is a shared object that its pending
// handlers keep alive; a closed link is marked and pruned, so a handler that
// completes late sees `closed` and returns.
#pragma once

#include <asio/ip/tcp.hpp>
#include <asio/ip/udp.hpp>
#include <asio/steady_timer.hpp>
#include <memory>
#include <random>
#include <vector>

#include "quadtrack/mocap/client/tcp_write_queue.hpp"
#include "quadtrack/mocap/vrpn_decoder.hpp"
#include "quadtrack/mocap/vrpn_encoder.hpp"
#include "quadtrack/mocap/vrpn_stream.hpp"
#include "quadtrack/sim/faulty_channel.hpp"
#include "quadtrack/sim/vrpn_server.hpp"
#include "quadtrack/sim/vrpn_server_frame.hpp"

namespace quadtrack::sim::detail {

namespace vrpn = mocap::vrpn;

struct ServerLink {
  ServerLink(asio::io_context& io, const vrpn::LinkEncoder& names, bool tcp_only_link);

  bool tcp_only;
  std::uint32_t id = 0;  // names the link to the UDP fault channel
  bool linked = false;   // the peer's cookie arrived
  bool closed = false;
  asio::ip::tcp::socket tcp;
  asio::ip::udp::socket udp_in;   // the inbound UDP port we announce
  asio::ip::udp::socket udp_out;  // connected to the port the client announced
  vrpn::LinkDecoder decoder;
  vrpn::StreamReader stream;
  vrpn::LinkEncoder encoder;  // the server's names, this link's sequence numbers
  mocap::TcpWriteQueue out;
  std::vector<std::uint8_t> datagram;
  vrpn::MessageWriter datagram_writer;
  std::vector<std::uint8_t> udp_in_buffer;
  asio::ip::udp::endpoint udp_in_source;
};

class ServerCore : public std::enable_shared_from_this<ServerCore> {
 public:
  ServerCore(asio::io_context& io, VrpnServerSettings settings);

  void start();
  void stop();
  void set_source(MocapPoseSource source);
  bool set_source(std::string_view tracker, MocapPoseSource source);
  std::uint16_t port() const { return port_; }
  std::size_t link_count() const;
  void drop_links();
  void set_udp_faults(const LinkFaultSettings& faults, std::uint64_t seed);
  void set_udp_faults_active(bool active);
  void set_spoof(const std::optional<std::string>& address, const Eigen::Vector3d& offset_m,
                 std::uint32_t seqno_ahead, bool same_port, double ramp_s);
  VrpnServerCounters counters() const;
  const VrpnServerSettings& settings() const { return settings_; }

 private:
  using LinkPtr = std::shared_ptr<ServerLink>;

  struct Tracker {
    VrpnTrackerSpec spec;
    std::int32_t sender = 0;
    MocapPoseSource source;
    int dropout_left = 0;
  };

  void bind();
  void register_names();
  LinkPtr new_link(bool tcp_only);

  void accept_next();
  void receive_request();
  void on_request(std::size_t size);

  void established(const LinkPtr& link);
  void read(const LinkPtr& link);
  void process(const LinkPtr& link);
  void on_cookie(const LinkPtr& link);
  void receive_udp_in(const LinkPtr& link);
  void handle(const LinkPtr& link, const vrpn::Decoded& message);
  void open_udp_out(ServerLink& link, const vrpn::UdpDescription& description);
  void learn(std::string_view name, bool sender);
  void answer_ping(const LinkPtr& link, std::string_view sender);

  void schedule_cycle();
  void on_cycle();
  std::optional<mocap::WorldPose> sample(Tracker& tracker, std::int32_t sensor);
  void send_report(const LinkPtr& link, std::int32_t sender, const vrpn::PosQuat& report,
                   const vrpn::TimeValue& time);
  void flush_datagram(const LinkPtr& link);
  void send_udp(const LinkPtr& link, std::span<const std::uint8_t> bytes);
  void deliver_udp(std::span<const std::uint8_t> bytes, std::uint32_t link_id);
  void spoof(const LinkPtr& link, std::int32_t sender, const vrpn::PosQuat& report,
             const vrpn::TimeValue& time);
  void flush(const LinkPtr& link);
  template <typename Write>
  bool queue(const LinkPtr& link, Write&& write);
  void close_link(const LinkPtr& link, const char* why);
  void prune();

  asio::io_context& io_;
  VrpnServerSettings settings_;
  WorldToMocap frame_;
  asio::ip::address_v4 address_;
  std::uint16_t port_ = 0;
  asio::ip::tcp::acceptor acceptor_;
  asio::ip::udp::socket request_socket_;
  std::vector<std::uint8_t> request_buffer_;
  asio::ip::udp::endpoint request_source_;
  asio::steady_timer cycle_timer_;
  std::chrono::steady_clock::time_point next_cycle_{};

  vrpn::LinkEncoder names_;  // the server's own names, in the reference's order
  std::int32_t pos_quat_type_ = 0;
  std::int32_t pong_type_ = 0;
  std::vector<Tracker> trackers_;
  std::vector<LinkPtr> links_;

  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};

  std::uint32_t next_link_id_ = 1;
  std::optional<FaultyChannel> udp_faults_;
  asio::ip::udp::socket spoof_socket_;
  Eigen::Vector3d spoof_offset_m_ = Eigen::Vector3d::Zero();
  std::uint32_t spoof_seqno_ahead_ = 0;
  bool spoofing_ = false;
  bool spoof_same_port_ = false;       // forgeries from the link's own socket
  double spoof_ramp_cycles_ = 0;       // report cycles over which the offset grows
  std::uint64_t spoof_from_cycle_ = 0;  // counters_.cycles when the spoof began
  std::vector<std::uint8_t> spoof_buffer_;

  VrpnServerCounters counters_;
  vrpn::ErrorCounts closed_rejected_;  // rejections counted by links already closed
  bool running_ = false;
};

}  // namespace quadtrack::sim::detail
