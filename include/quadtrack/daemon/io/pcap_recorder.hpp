// `quadtrackd --record FILE.pcap`: a quadtrack::DatagramTap that copies every
// datagram and TCP payload it is shown into a bounded ring (never blocks,
// never allocates; drops are counted), and a writer thread that writes them
// as a standard pcap (libpcap, Linux cooked frames "SLL" with synthesized
// IPv4 + UDP/TCP headers carrying the real addresses and ports, receive
// timestamps to the nanosecond: a nanosecond pcap, so that a replay sees each
// datagram at the time the daemon saw it) that Wireshark, tcpdump and
// quadtrack-inspect open.
//
// TCP: payloads become segments with per-flow sequence numbers (the
// producer numbers them, so a dropped segment leaves a hole the reader sees
// as a gap rather than a corrupt stream) and the reverse flow's as ACK. No
// SYN is synthesized (the tap does not see the handshake); readers treat the
// capture as started mid-connection, which quadtrack-inspect handles. A TCP
// payload longer than a slot is split into segments; a longer UDP datagram
// is truncated (caplen < len, as a snap length would; Wireshark shows such
// frames, quadtrack-inspect's reader skips them).
//
// quadtrackd constructs it at start-up with the --record path (throws
// PcapRecorderError naming the file: exit 73) and hands it to
// VrpnClient::set_tap and Session::set_tap before start(); on_datagram is
// called on the flight thread only (one producer). The destructor drains,
// flushes and closes.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "quadtrack/common/datagram_tap.hpp"

namespace quadtrack::daemon {

class PcapRecorderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PcapRecorder final : public DatagramTap {
 public:
  // Payload bytes per ring slot: a full-mode navdata packet (2120) fits.
  static constexpr std::size_t kSlotBytes = 4096;

  explicit PcapRecorder(const std::string& path, std::size_t ring_records = 1024);
  ~PcapRecorder() override;
  PcapRecorder(const PcapRecorder&) = delete;
  PcapRecorder& operator=(const PcapRecorder&) = delete;

  // The producer thread (one). Never blocks.
  void on_datagram(const TapRecord& record) noexcept override;

  // Any thread.
  std::uint64_t records() const noexcept;    // frames written
  std::uint64_t dropped() const noexcept;    // frames the ring could not take
  std::uint64_t truncated() const noexcept;  // UDP datagrams longer than kSlotBytes
  const std::string& path() const noexcept;
  // Waits (bounded) until everything pushed so far is written and flushed to the file.
  bool drain(std::chrono::milliseconds timeout) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace quadtrack::daemon
