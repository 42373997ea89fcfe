// VrpnCapture's TCP reassembly: capture c's packets replayed with
// retransmits, overlaps and reordering decode exactly as the clean capture;
// a lost segment is counted as a gap.
#include <catch2/catch.hpp>
#include <random>

#include "capture_support.hpp"

using namespace quadtrack;
using namespace quadtrack::test;

namespace {

struct StoredPacket {
  inspect::CapturedPacket packet;
  std::vector<std::uint8_t> payload;
};

std::vector<StoredPacket> load(const std::string& file) {
  std::vector<StoredPacket> packets;
  std::string error;
  auto reader = inspect::PcapReader::open(kCaptureDir + file, error);
  REQUIRE(reader);
  inspect::CapturedPacket packet;
  while (reader->next(packet)) {
    packets.push_back({packet, {packet.payload.begin(), packet.payload.end()}});
    packets.back().packet.payload = {};
  }
  return packets;
}

struct Replay {
  std::vector<Report> reports;
  inspect::VrpnCaptureCounters counters;
};

Replay replay(std::vector<StoredPacket>& packets) {
  Replay result;
  inspect::VrpnCapture capture;
  const auto handler = [&](const inspect::VrpnEvent& event) {
    if (event.kind != inspect::VrpnEvent::Kind::kMessage) return;
    if (const auto* p = std::get_if<mocap::vrpn::PosQuat>(&event.message->body)) {
      Report r;
      r.kind = "pos";
      r.tv_sec = event.message->header.time.sec;
      r.tv_usec = event.message->header.time.usec;
      r.vec = p->pos;
      r.quat = p->quat;
      result.reports.push_back(r);
    }
  };
  for (auto& stored : packets) {
    stored.packet.payload = stored.payload;
    capture.feed(stored.packet, handler);
  }
  capture.finish(handler);
  result.counters = capture.counters();
  return result;
}

bool same(const std::vector<Report>& a, const std::vector<Report>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].tv_sec != b[i].tv_sec || a[i].tv_usec != b[i].tv_usec || a[i].vec != b[i].vec ||
        a[i].quat != b[i].quat)
      return false;
  return true;
}

// Splits a data segment into two overlapping ones: [0, cut + 8) and [cut, end).
void split_with_overlap(std::vector<StoredPacket>& packets, std::size_t index, std::size_t cut) {
  StoredPacket second = packets[index];
  const std::size_t size = packets[index].payload.size();
  packets[index].payload.resize(std::min(size, cut + 8));
  second.payload.erase(second.payload.begin(), second.payload.begin() + static_cast<long>(cut));
  second.packet.tcp_sequence += static_cast<std::uint32_t>(cut);
  packets.insert(packets.begin() + static_cast<long>(index) + 1, second);
}

}  // namespace

TEST_CASE("retransmitted overlapping and reordered segments decode as the clean stream") {
  auto clean_packets = load("c_tcp_only_vel_acc.pcap");
  const Replay clean = replay(clean_packets);
  REQUIRE(clean.reports.size() == 400);
  CHECK(clean.counters.tcp_duplicates == 0);
  CHECK(clean.counters.tcp_out_of_order == 0);

  auto packets = clean_packets;
  std::vector<std::size_t> data;  // server -> client segments with payload
  for (std::size_t i = 0; i < packets.size(); ++i)
    if (packets[i].packet.source.port == 3883 && !packets[i].payload.empty()) data.push_back(i);
  REQUIRE(data.size() > 300);
  std::mt19937 rng(7);
  // Work backwards so that earlier indices stay valid.
  for (std::size_t n = data.size() - 2; n > 2; n -= 7) {
    const std::size_t i = data[n];
    switch (rng() % 3) {
      case 0:  // retransmit later
        packets.insert(packets.begin() + static_cast<long>(i) + 3, packets[i]);
        break;
      case 1:  // arrives after the next segment
        std::swap(packets[i], packets[data[n + 1]]);
        break;
      case 2:
        split_with_overlap(packets, i, 1 + rng() % (packets[i].payload.size() - 1));
        break;
    }
  }
  const Replay messy = replay(packets);
  CHECK(messy.counters.tcp_duplicates > 10);
  CHECK(messy.counters.tcp_out_of_order > 10);
  CHECK(messy.counters.tcp_gaps == 0);
  CHECK(messy.counters.decoder.rejected.total() == 0);
  CHECK(same(messy.reports, clean.reports));
}

TEST_CASE("copies of a held segment retransmitted while its hole is open are held once") {
  auto clean_packets = load("c_tcp_only_vel_acc.pcap");
  const Replay clean = replay(clean_packets);
  REQUIRE(clean.reports.size() == 400);
  std::vector<std::size_t> data;  // server -> client segments with payload
  for (std::size_t i = 0; i < clean_packets.size(); ++i)
    if (clean_packets[i].packet.source.port == 3883 && !clean_packets[i].payload.empty())
      data.push_back(i);
  REQUIRE(data.size() > 101);
  const std::size_t hole = data[100];  // arrives late...
  const std::size_t held = data[101];  // ...after this one and its copies
  const std::size_t size = clean_packets[held].payload.size();
  REQUIRE(size > 0);
  // More copies than the 1 MiB hold limit of VrpnCapture if each were counted.
  const std::size_t many = (std::size_t{1} << 20) / size + 2;
  for (const std::size_t copies : {std::size_t{1}, std::size_t{2}, many}) {
    INFO(copies << " copies of a " << size << "-byte segment");
    std::vector<StoredPacket> packets(clean_packets.begin(),
                                      clean_packets.begin() + static_cast<long>(hole));
    for (std::size_t c = 0; c < 1 + copies; ++c) packets.push_back(clean_packets[held]);
    packets.push_back(clean_packets[hole]);
    for (std::size_t i = hole + 1; i < clean_packets.size(); ++i)
      if (i != held) packets.push_back(clean_packets[i]);
    const Replay result = replay(packets);
    CHECK(result.counters.tcp_gaps == 0);
    CHECK(result.counters.tcp_out_of_order == 1 + copies);
    CHECK(result.counters.decoder.rejected.total() == 0);
    CHECK(same(result.reports, clean.reports));
  }
}

TEST_CASE("a segment that never arrives is a gap and the direction stops there") {
  auto packets = load("c_tcp_only_vel_acc.pcap");
  std::size_t dropped = 0, seen = 0;
  for (std::size_t i = 0; i < packets.size(); ++i) {
    if (packets[i].packet.source.port == 3883 && !packets[i].payload.empty() && ++seen == 100) {
      dropped = i;
      break;
    }
  }
  REQUIRE(dropped > 0);
  packets.erase(packets.begin() + static_cast<long>(dropped));
  const Replay result = replay(packets);
  CHECK(result.counters.tcp_gaps == 1);
  // The reports before the hole are all there (the first segments carry the cookie
  // and names; then one pos+vel+acc pass per segment).
  CHECK(result.reports.size() >= 95);
  CHECK(result.reports.size() < 100);
}

TEST_CASE("a capture of many reconnects keeps a bounded number of links and decodes them all") {
  const auto session = load("f_raw_tcp.pcap");
  std::vector<StoredPacket> packets;
  constexpr int kSessions = 100;
  for (int i = 0; i < kSessions; ++i) {
    for (auto stored : session) {  // the client reconnects from the next port
      if (stored.packet.source.port != 3883) stored.packet.source.port += i;
      if (stored.packet.destination.port != 3883) stored.packet.destination.port += i;
      packets.push_back(stored);
      if ((stored.packet.tcp_flags & inspect::tcp_flags::kSyn) != 0 && i % 10 == 0)
        packets.push_back(stored);  // a retransmitted SYN is not a new link
    }
  }
  const Replay result = replay(packets);
  CHECK(result.counters.links == kSessions);
  CHECK(result.counters.links_forgotten == kSessions - 64);
  CHECK(result.reports.size() == 202u * kSessions);
  CHECK(result.counters.decoder.rejected.total() == 0);
}

TEST_CASE("random packets and mutated real packets never crash the capture follower") {
  auto packets = load("a_full_session_udp.pcap");
  auto more = load("c_tcp_only_vel_acc.pcap");
  packets.insert(packets.end(), more.begin(), more.end());
  std::mt19937 rng(99);
  auto chaos = packets;
  for (auto& stored : chaos) {
    switch (rng() % 6) {
      case 0:
        stored.packet.tcp_sequence = static_cast<std::uint32_t>(rng());
        break;
      case 1:
        stored.packet.tcp_flags = static_cast<std::uint8_t>(rng());
        break;
      case 2:
        if (!stored.payload.empty()) stored.payload[rng() % stored.payload.size()] ^= 0xff;
        break;
      case 3:
        stored.payload.resize(rng() % (stored.payload.size() + 1));
        break;
      default:
        break;
    }
  }
  const Replay broken = replay(chaos);
  CHECK(broken.counters.packets > 0);
  // Holes stop a TCP direction; the damage is counted, not crashed on.
  CHECK(broken.counters.tcp_gaps + broken.counters.decoder.rejected.total() > 0);

  // Damaged UDP datagrams cost only themselves.
  auto flipped = load("a_full_session_udp.pcap");
  int damaged = 0;
  for (auto& stored : flipped) {
    if (stored.packet.transport != inspect::Transport::kUdp || stored.payload.size() != 88)
      continue;
    if (rng() % 10 != 0) continue;
    stored.payload[32 + rng() % 56] = 0xff;  // a double becomes NaN or some other number
    stored.payload[80] = 0xff;               // quat w (bytes 80..87): 0xffff... is NaN
    stored.payload[81] = 0xff;
    ++damaged;
  }
  REQUIRE(damaged > 20);
  const Replay result = replay(flipped);
  CHECK(result.reports.size() == 498u - static_cast<unsigned>(damaged));
  CHECK(result.counters.decoder.rejected[mocap::vrpn::Error::kNonFinite] ==
        static_cast<std::uint64_t>(damaged));
}
