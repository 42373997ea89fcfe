#include "quadtrack/daemon/io/pcap_recorder.hpp"

#include <pcap/pcap.h>

#include <array>
#include <atomic>
#include <cstring>
#include <map>
#include <thread>
#include <tuple>

#include "quadtrack/common/thread_name.hpp"
#include "quadtrack/daemon/io/spsc_ring.hpp"

namespace quadtrack::daemon {
namespace {

constexpr std::size_t kSllBytes = 16;
constexpr std::size_t kIpBytes = 20;
constexpr std::size_t kUdpBytes = 8;
constexpr std::size_t kTcpBytes = 20;
constexpr std::size_t kMaxFrame = kSllBytes + kIpBytes + kTcpBytes + PcapRecorder::kSlotBytes;
constexpr std::size_t kMaxFlows = 32;  // TCP flows numbered by the producer (oldest reused)

struct Slot {
  TapTransport transport = TapTransport::kUdp;
  TapDirection direction = TapDirection::kIn;
  TapEndpoint source;
  TapEndpoint destination;
  TimePoint time{};
  std::uint32_t tcp_sequence = 0;
  std::uint32_t original_length = 0;  // payload bytes on the wire
  std::uint16_t length = 0;           // payload bytes kept
  std::array<std::uint8_t, PcapRecorder::kSlotBytes> payload;
};

struct Flow {
  TapEndpoint source;
  TapEndpoint destination;
  std::uint32_t next_sequence = 0;
  std::uint64_t last_use = 0;
  bool used = false;
};

bool same(const TapEndpoint& a, const TapEndpoint& b) {
  return a.address == b.address && a.port == b.port;
}

void put16(std::uint8_t* p, std::uint16_t v) {
  p[0] = static_cast<std::uint8_t>(v >> 8);
  p[1] = static_cast<std::uint8_t>(v);
}
void put32(std::uint8_t* p, std::uint32_t v) {
  put16(p, static_cast<std::uint16_t>(v >> 16));
  put16(p + 2, static_cast<std::uint16_t>(v));
}

std::uint32_t sum16(const std::uint8_t* p, std::size_t n, std::uint32_t sum = 0) {
  for (std::size_t i = 0; i + 1 < n; i += 2)
    sum += static_cast<std::uint32_t>(p[i] << 8 | p[i + 1]);
  if (n % 2 != 0) sum += static_cast<std::uint32_t>(p[n - 1] << 8);
  return sum;
}
std::uint16_t fold(std::uint32_t sum) {
  while (sum >> 16 != 0) sum = (sum & 0xffff) + (sum >> 16);
  return static_cast<std::uint16_t>(~sum);
}

// An initial sequence number per flow that differs between flows.
std::uint32_t initial_sequence(const TapEndpoint& s, const TapEndpoint& d) {
  std::uint32_t h = 2166136261u;
  for (const std::uint32_t v :
       {s.address, std::uint32_t{s.port}, d.address, std::uint32_t{d.port}}) {
    h = (h ^ v) * 16777619u;
  }
  return h;
}

}  // namespace

struct PcapRecorder::Impl {
  Impl(const std::string& file, std::size_t ring_records) : path(file), ring(ring_records) {
    // Nanosecond timestamps: each frame's time is the daemon's own receive
    // (or send) time to the nanosecond, so a replay sees what the loop saw.
    pcap = ::pcap_open_dead_with_tstamp_precision(DLT_LINUX_SLL, 65535, PCAP_TSTAMP_PRECISION_NANO);
    if (pcap == nullptr) throw PcapRecorderError("--record " + path + ": pcap_open_dead failed");
    dumper = ::pcap_dump_open(pcap, path.c_str());
    if (dumper == nullptr) {
      const std::string why = ::pcap_geterr(pcap);
      ::pcap_close(pcap);
      throw PcapRecorderError("--record " + path + ": cannot write: " + why);
    }
    // Steady receive times become wall-clock timestamps through one offset taken now.
    wall_origin = std::chrono::system_clock::now();
    steady_origin = Clock::now();
    writer = std::thread([this] {
      name_this_thread("qt-pcap");
      run();
    });
  }

  ~Impl() {
    stop.store(true, std::memory_order_release);
    writer.join();
    ::pcap_dump_close(dumper);
    ::pcap_close(pcap);
  }

  // --- producer --------------------------------------------------------------
  std::uint32_t claim_sequence(const TapRecord& r, std::size_t bytes) noexcept {
    Flow* flow = nullptr;
    Flow* oldest = &flows[0];
    for (Flow& f : flows) {
      if (f.used && same(f.source, r.source) && same(f.destination, r.destination)) {
        flow = &f;
        break;
      }
      if (!f.used || f.last_use < oldest->last_use) oldest = &f;
    }
    if (flow == nullptr) {
      flow = oldest;
      flow->used = true;
      flow->source = r.source;
      flow->destination = r.destination;
      flow->next_sequence = initial_sequence(r.source, r.destination);
    }
    flow->last_use = ++use_clock;
    const std::uint32_t sequence = flow->next_sequence;
    flow->next_sequence += static_cast<std::uint32_t>(bytes);
    return sequence;
  }

  void push(const TapRecord& r, std::size_t offset, std::size_t length, std::uint32_t sequence,
            std::uint32_t original) noexcept {
    const bool ok = ring.try_push_with([&](Slot& s) {
      s.transport = r.transport;
      s.direction = r.direction;
      s.source = r.source;
      s.destination = r.destination;
      s.time = r.time;
      s.tcp_sequence = sequence;
      s.original_length = original;
      s.length = static_cast<std::uint16_t>(length);
      if (length > 0) std::memcpy(s.payload.data(), r.payload.data() + offset, length);
    });
    if (ok) {
      pushed.fetch_add(1, std::memory_order_release);
    } else {
      dropped.fetch_add(1, std::memory_order_relaxed);
    }
  }

  void on_datagram(const TapRecord& r) noexcept {
    const std::size_t size = r.payload.size();
    if (r.transport == TapTransport::kUdp) {
      const std::size_t kept = size < kSlotBytes ? size : kSlotBytes;
      if (kept < size) truncated.fetch_add(1, std::memory_order_relaxed);
      push(r, 0, kept, 0, static_cast<std::uint32_t>(size > 65507 ? 65507 : size));
      return;
    }
    if (size == 0) return;
    for (std::size_t offset = 0; offset < size; offset += kSlotBytes) {
      const std::size_t n = size - offset < kSlotBytes ? size - offset : kSlotBytes;
      push(r, offset, n, claim_sequence(r, n), static_cast<std::uint32_t>(n));
    }
  }

  // --- writer ----------------------------------------------------------------
  void run() {
    for (;;) {
      const bool stopping = stop.load(std::memory_order_acquire);
      bool any = false;
      while (Slot* s = ring.front()) {
        write(*s);
        ring.release();
        any = true;
        handled.fetch_add(1, std::memory_order_release);
      }
      if (any) {
        ::pcap_dump_flush(dumper);
        flushed.store(handled.load(std::memory_order_acquire), std::memory_order_release);
      }
      if (stopping && ring.front() == nullptr) return;
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  void write(const Slot& s) {
    std::array<std::uint8_t, kMaxFrame> frame{};
    std::uint8_t* p = frame.data();
    // Linux cooked header (big-endian): packet type, ARPHRD, address length, address, protocol.
    put16(p, s.direction == TapDirection::kIn ? 0 : 4);  // 0: to us, 4: sent by us
    put16(p + 2, 772);                                   // ARPHRD_LOOPBACK-like: no MAC to show
    put16(p + 4, 0);
    put16(p + 14, 0x0800);  // IPv4
    const bool tcp = s.transport == TapTransport::kTcp;
    const std::size_t l4 = tcp ? kTcpBytes : kUdpBytes;
    std::uint8_t* ip = p + kSllBytes;
    const std::size_t ip_total = kIpBytes + l4 + s.original_length;
    ip[0] = 0x45;
    put16(ip + 2, static_cast<std::uint16_t>(ip_total > 65535 ? 65535 : ip_total));
    put16(ip + 4, ip_id++);
    put16(ip + 6, 0x4000);  // don't fragment
    ip[8] = 64;
    ip[9] = tcp ? 6 : 17;
    put32(ip + 12, s.source.address);
    put32(ip + 16, s.destination.address);
    put16(ip + 10, fold(sum16(ip, kIpBytes)));
    std::uint8_t* h = ip + kIpBytes;
    put16(h, s.source.port);
    put16(h + 2, s.destination.port);
    std::uint8_t* data = h + l4;
    std::memcpy(data, s.payload.data(), s.length);
    // Pseudo-header sum for the UDP/TCP checksum (over the kept bytes: exact unless truncated).
    std::uint32_t pseudo = sum16(ip + 12, 8);
    pseudo += tcp ? 6 : 17;
    pseudo += static_cast<std::uint32_t>(l4 + s.length);
    if (tcp) {
      const auto key = std::make_tuple(s.source.address, s.source.port, s.destination.address,
                                       s.destination.port);
      const auto reverse = std::make_tuple(s.destination.address, s.destination.port,
                                           s.source.address, s.source.port);
      next_seq[key] = s.tcp_sequence + s.length;
      const auto back = next_seq.find(reverse);
      const std::uint32_t ack =
          back != next_seq.end() ? back->second : initial_sequence(s.destination, s.source);
      put32(h + 4, s.tcp_sequence);
      put32(h + 8, ack);
      h[12] = 5 << 4;
      h[13] = 0x18;  // PSH | ACK
      put16(h + 14, 65535);
      put16(h + 16, fold(sum16(h, kTcpBytes + s.length, pseudo)));
    } else {
      put16(h + 4, static_cast<std::uint16_t>(kUdpBytes + s.original_length));
      const std::uint16_t checksum = fold(sum16(h, kUdpBytes + s.length, pseudo));
      put16(h + 6, s.length == s.original_length ? (checksum == 0 ? 0xffff : checksum) : 0);
    }
    const std::size_t captured = kSllBytes + kIpBytes + l4 + s.length;
    pcap_pkthdr header{};
    const auto wall = wall_origin + std::chrono::duration_cast<std::chrono::system_clock::duration>(
                                        s.time - steady_origin);
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(wall.time_since_epoch());
    header.ts.tv_sec = static_cast<time_t>(ns.count() / 1000000000);
    header.ts.tv_usec = static_cast<suseconds_t>(ns.count() % 1000000000);  // ns in a nano pcap
    header.caplen = static_cast<bpf_u_int32>(captured);
    header.len = static_cast<bpf_u_int32>(kSllBytes + ip_total);
    ::pcap_dump(reinterpret_cast<u_char*>(dumper), &header, frame.data());
    written.fetch_add(1, std::memory_order_relaxed);
  }

  const std::string path;
  detail::SpscRing<Slot> ring;
  pcap_t* pcap = nullptr;
  pcap_dumper_t* dumper = nullptr;
  std::chrono::system_clock::time_point wall_origin;
  TimePoint steady_origin;
  std::thread writer;
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> pushed{0}, handled{0}, flushed{0}, written{0}, dropped{0},
      truncated{0};
  // Producer only.
  std::array<Flow, kMaxFlows> flows{};
  std::uint64_t use_clock = 0;
  // Writer only.
  std::map<std::tuple<std::uint32_t, std::uint16_t, std::uint32_t, std::uint16_t>, std::uint32_t>
      next_seq;
  std::uint16_t ip_id = 1;
};

PcapRecorder::PcapRecorder(const std::string& path, std::size_t ring_records)
    : impl_(std::make_unique<Impl>(path, ring_records)) {}

PcapRecorder::~PcapRecorder() = default;

void PcapRecorder::on_datagram(const TapRecord& record) noexcept { impl_->on_datagram(record); }

std::uint64_t PcapRecorder::records() const noexcept {
  return impl_->written.load(std::memory_order_relaxed);
}
std::uint64_t PcapRecorder::dropped() const noexcept {
  return impl_->dropped.load(std::memory_order_relaxed);
}
std::uint64_t PcapRecorder::truncated() const noexcept {
  return impl_->truncated.load(std::memory_order_relaxed);
}
const std::string& PcapRecorder::path() const noexcept { return impl_->path; }

bool PcapRecorder::drain(std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (impl_->flushed.load(std::memory_order_acquire) <
         impl_->pushed.load(std::memory_order_acquire)) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace quadtrack::daemon
