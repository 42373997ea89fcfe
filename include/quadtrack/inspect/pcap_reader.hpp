// Reads UDP and TCP packets from a pcap file (libpcap), for quadtrack-inspect,
// quadtrack-replay and the capture tests. Link layers: Ethernet (with one VLAN
// tag), BSD and OpenBSD loopback, Linux cooked v1 and v2, raw IP. Timestamps
// keep nanoseconds where the file has them (microsecond files read as whole
// microseconds).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>

namespace quadtrack::inspect {

enum class Transport { kUdp, kTcp };

struct Endpoint {
  std::uint32_t ipv4 = 0;  // host byte order
  std::uint16_t port = 0;
  std::string to_string() const;  // "127.0.0.1:3883"
  friend bool operator==(const Endpoint&, const Endpoint&) = default;
  friend auto operator<=>(const Endpoint&, const Endpoint&) = default;
};

namespace tcp_flags {
inline constexpr std::uint8_t kFin = 0x01, kSyn = 0x02, kRst = 0x04, kPsh = 0x08, kAck = 0x10;
}

struct CapturedPacket {
  std::uint64_t frame = 0;  // 1-based, as Wireshark numbers frames
  // Capture time. Nanosecond pcaps (quadtrackd --record) keep every digit;
  // microsecond ones read as whole microseconds (ts_nsec a multiple of 1000).
  std::int64_t ts_sec = 0;
  std::int64_t ts_nsec = 0;
  Transport transport = Transport::kUdp;
  Endpoint source;
  Endpoint destination;
  std::uint32_t tcp_sequence = 0;
  std::uint8_t tcp_flags = 0;
  std::span<const std::uint8_t> payload;  // valid until the next call to next()
  double time_s() const {
    return static_cast<double>(ts_sec) + 1e-9 * static_cast<double>(ts_nsec);
  }
};

class PcapReader {
 public:
  // Opens the file; returns nullptr and sets `error` on failure.
  static std::unique_ptr<PcapReader> open(const std::string& path, std::string& error);
  // The same for a capture in memory (the fuzz target: no file per input);
  // `bytes` must outlive the reader.
  static std::unique_ptr<PcapReader> open_memory(std::span<const std::uint8_t> bytes,
                                                 std::string& error);
  ~PcapReader();
  PcapReader(const PcapReader&) = delete;
  PcapReader& operator=(const PcapReader&) = delete;

  // The next UDP or TCP packet over IPv4; other frames are skipped. False at
  // the end of the file, or on a read error (then error() says what).
  bool next(CapturedPacket& packet);
  // "" after a clean end; else libpcap's reason (a truncated file, ...).
  const std::string& error() const { return error_; }
  std::uint64_t frames() const { return frame_; }  // frames read so far, skipped ones too
  int link_type() const { return link_type_; }     // DLT_*

 private:
  PcapReader() = default;
  static std::unique_ptr<PcapReader> adopt(void* pcap);  // a pcap_t*
  struct Handle;
  std::unique_ptr<Handle> handle_;
  int link_type_ = 0;
  std::uint64_t frame_ = 0;
  std::string error_;
};

}  // namespace quadtrack::inspect
