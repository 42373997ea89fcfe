// Internals of VrpnClient: the link state machine on one io_context. Every
// asynchronous handler holds the implementation alive (shared_from_this) and carries
// the generation it was started in, so a handler that completes after its
// link was dropped does nothing.
#pragma once

#include <asio/ip/tcp.hpp>
#include <asio/ip/udp.hpp>
#include <asio/steady_timer.hpp>
#include <atomic>
#include <functional>
#include <memory>
#include <vector>

#include "quadtrack/common/clock.hpp"
#include "quadtrack/common/latest_value.hpp"
#include "quadtrack/mocap/client/backoff.hpp"
#include "quadtrack/mocap/client/report_rate.hpp"
#include "quadtrack/mocap/client/vrpn_client.hpp"
#include "quadtrack/mocap/frames.hpp"
#include "quadtrack/mocap/tcp_write_queue.hpp"
#include "quadtrack/mocap/vrpn_decoder.hpp"
#include "quadtrack/mocap/vrpn_encoder.hpp"
#include "quadtrack/mocap/vrpn_stream.hpp"

namespace quadtrack::mocap::detail {

class ClientImpl : public std::enable_shared_from_this<ClientImpl> {
 public:
  ClientImpl(asio::io_context& io, ClientSettings settings);

  void start();
  void stop();
  bool inject_udp_unreachable();

  // Readable from any thread.
  const ClientSettings& settings() const { return settings_; }
  std::size_t subscription_count() const { return subscriptions_.size(); }
  bool latest(std::size_t index, TrackedPose& out) const;
  ClientCounters counters() const;
  IgnoredTrackers ignored_trackers() const { return ignored_slot_.load(); }
  LinkState state() const { return state_.load(std::memory_order_acquire); }
  std::uint16_t tcp_listen_port() const { return tcp_port_.load(std::memory_order_relaxed); }
  std::uint16_t udp_port() const { return udp_port_.load(std::memory_order_relaxed); }

  std::function<void(std::size_t, const TrackedPose&)> pose_callback;
  DatagramTap* tap = nullptr;  // set before start()

 private:
  struct SubscriptionState {
    Subscription subscription;
    LatestValue<TrackedPose> slot;
    ReportRate rate;  // measured report rate (the first report of a link restarts it)
    std::uint64_t sequence = 0;
  };

  bool current(std::uint64_t generation) const { return running_ && generation == generation_; }
  void set_state(LinkState state) { state_.store(state, std::memory_order_release); }

  // Attempt lifecycle.
  void begin_attempt();
  bool resolve_server();
  void open_callback_sockets();
  void connect_tcp_only();
  void send_request();
  void schedule_request();
  void accept_next();
  void on_accepted(asio::ip::tcp::socket socket);
  void established();
  void arm_handshake_timer();
  void on_cookie();
  void schedule_tick();
  void on_tick();
  void drop(DropReason reason, const std::string& detail);
  void close_sockets();
  void schedule_retry();

  // Input.
  void read_tcp();
  void process_stream(TimePoint now);  // `now`: when the bytes were read
  void receive_udp();
  void read_datagrams(std::uint64_t generation);
  void on_datagram(std::size_t size, TimePoint received);
  void tap_record(TapTransport transport, TapDirection direction, const TapEndpoint& source,
                  const TapEndpoint& destination, TimePoint time,
                  std::span<const std::uint8_t> bytes);
  void handle(const vrpn::Decoded& message, TimePoint now);
  void on_pos_quat(const vrpn::Decoded& message, TimePoint now);
  void answer_ping(std::string_view sender);
  void note_ignored(std::string_view sender, std::int32_t sensor);

  // Output.
  template <typename Write>
  bool queue(Write&& write);
  void flush();
  void send_ping();

  void publish_counters();

  asio::io_context& io_;
  ClientSettings settings_;
  FrameConverter converter_;
  Backoff backoff_;

  asio::ip::address_v4 server_address_;
  asio::ip::address_v4 local_address_;
  asio::ip::tcp::acceptor acceptor_;
  asio::ip::tcp::socket tcp_;
  asio::ip::udp::socket udp_;
  asio::ip::udp::socket request_socket_;
  asio::steady_timer retry_timer_;
  asio::steady_timer request_timer_;
  asio::steady_timer handshake_timer_;
  asio::steady_timer tick_timer_;

  vrpn::LinkDecoder decoder_;
  vrpn::StreamReader stream_;
  vrpn::LinkEncoder encoder_;
  std::int32_t ping_type_ = -1;
  std::int32_t pong_type_ = -1;
  TcpWriteQueue out_;
  std::vector<std::uint8_t> datagram_;
  asio::ip::udp::endpoint datagram_source_;
  asio::ip::udp::endpoint udp_peer_;   // where this link's UDP reports come from...
  bool udp_peer_locked_ = false;       // ...once its first valid datagram came
  std::uint64_t foreign_at_link_ = 0;  // counters_.udp_foreign when this link began
  TapEndpoint tcp_local_;              // the TCP link's endpoints, for the tap
  TapEndpoint tcp_remote_;
  TapEndpoint udp_local_;  // the UDP report socket
  std::array<std::uint8_t, 32> request_{};

  std::vector<std::unique_ptr<SubscriptionState>> subscriptions_;
  ClientCounters counters_;              // io thread's own; published to counters_slot_
  std::uint64_t refused_callbacks_ = 0;  // call-back peers not from the server (log rate)
  LatestValue<ClientCounters> counters_slot_;
  IgnoredTrackers ignored_;  // io thread's own; published to ignored_slot_ when it changes
  LatestValue<IgnoredTrackers> ignored_slot_;
  std::atomic<LinkState> state_{LinkState::kStopped};
  std::atomic<std::uint16_t> tcp_port_{0};
  std::atomic<std::uint16_t> udp_port_{0};

  std::uint64_t generation_ = 0;
  bool running_ = false;
  bool linked_ = false;  // this attempt completed the cookie exchange
  TimePoint link_start_{};
  TimePoint last_receive_{};
  TimePoint last_ping_{};
};

}  // namespace quadtrack::mocap::detail
