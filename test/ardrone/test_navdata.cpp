#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "quadtrack/ardrone/navdata.hpp"
#include "quadtrack/ardrone/navdata_encoder.hpp"

using namespace quadtrack::ardrone;

namespace {
using Bytes = std::vector<std::uint8_t>;
Bytes copy(std::span<const std::uint8_t> s) { return Bytes(s.begin(), s.end()); }

void put16(Bytes& b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(Bytes& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<std::uint8_t>(v >> (8 * i));
}
// Rewrites the trailing checksum block so that only the intended defect remains.
void reseal(Bytes& b) {
  put32(b, b.size() - 4, navdata_checksum(std::span(b).first(b.size() - 8)));
}

NavdataDemo sample_demo() {
  NavdataDemo d;
  d.ctrl_state = make_ctrl_state(CtrlState::kHovering, hovering_minor::kLostCom);
  d.battery_pct = 87;
  d.theta_mdeg = 2974.0f;
  d.phi_mdeg = -1500.5f;
  d.psi_mdeg = -179000.0f;
  d.altitude_mm = 1234;
  d.vx_mm_s = 0.0585f;
  d.vy_mm_s = -0.88f;
  d.vz_mm_s = 12.5f;
  d.num_frames = 4242;
  return d;
}

constexpr std::uint32_t kFlyingState = 0x4f800491;  // node-ar-drone against a drone, flying
}  // namespace

TEST_CASE("the forum's real bootstrap packet decodes and is re-encoded byte for byte") {
  // 88776655 100c804f 01000000 00000000 ffff 0800 a6020000 (docs/protocols/ardrone.md §5.2)
  const Bytes forum = {0x88, 0x77, 0x66, 0x55, 0x10, 0x0c, 0x80, 0x4f, 0x01, 0x00, 0x00, 0x00,
                       0x00, 0x00, 0x00, 0x00, 0xff, 0xff, 0x08, 0x00, 0xa6, 0x02, 0x00, 0x00};
  Navdata n;
  REQUIRE(decode_navdata(forum, n) == NavdataError::kOk);
  CHECK(n.magic == kNavdataMagic);
  CHECK(n.state == 0x4f800c10u);
  CHECK(n.sequence == 1);
  CHECK(n.vision_flag == 0);
  CHECK(n.bootstrap());
  CHECK(state_bits::has(n.state, state_bits::kNavdataDemo));
  CHECK(state_bits::has(n.state, state_bits::kComWatchdog));
  CHECK_FALSE(state_bits::has(n.state, state_bits::kFlying));
  CHECK_FALSE(n.has_demo);
  CHECK(n.checksum_stored == 678);
  CHECK(n.checksum_ok);
  REQUIRE(n.tags().size() == 1);
  CHECK(n.tags()[0] == option_tag::kChecksum);

  NavdataWriter writer;
  CHECK(copy(writer.bootstrap(0x4f800c10u, 1, 0)) == forum);
  CHECK(writer.bytes().size() == kBootstrapPacketBytes);
}

TEST_CASE("a demo packet round-trips with its fields and SI conversions") {
  NavdataWriter writer;
  const NavdataDemo demo = sample_demo();
  const Bytes packet = copy(writer.demo_packet(kFlyingState, 77, demo));
  CHECK(packet.size() == kDemoPacketBytes);

  Navdata n;
  REQUIRE(decode_navdata(packet, n) == NavdataError::kOk);
  CHECK(n.state == kFlyingState);
  CHECK(n.sequence == 77);
  CHECK(n.vision_flag == 1);
  REQUIRE(n.has_demo);
  CHECK(n.demo == demo);
  CHECK(n.demo.major() == static_cast<std::uint16_t>(CtrlState::kHovering));
  CHECK(ctrl_state_name(n.demo.major()) == "hovering");
  CHECK(ctrl_minor_name(n.demo.major(), n.demo.minor()) == "lost_com");
  CHECK(n.demo.theta_rad() == Approx(2.974 * M_PI / 180.0).epsilon(1e-12));
  CHECK(n.demo.psi_rad() == Approx(-179.0 * M_PI / 180.0).epsilon(1e-12));
  CHECK(n.demo.altitude_m() == Approx(1.234));
  CHECK(n.demo.vz_m_s() == Approx(0.0125));
  const std::vector<std::uint16_t> tags(n.tags().begin(), n.tags().end());
  CHECK(tags == std::vector<std::uint16_t>{0, 16, 0xffff});
  CHECK(n.checksum_ok);
  CHECK(n.checksum_computed == navdata_checksum(std::span(packet).first(packet.size() - 8)));
  // The demo block's own bytes at their documented offsets (docs/protocols/ardrone.md §5.5).
  CHECK(packet[16] == 0);          // tag 0
  CHECK(packet[18] == 148);        // size 148
  CHECK(packet[16 + 4 + 2] == 4);  // ctrl_state major (high half, little endian)
  CHECK(packet[16 + 8] == 87);     // battery
  CHECK(packet[16 + 24] == 0xd2);  // 1234 = 0x04d2
  CHECK(packet[16 + 96] == 3);     // detection camera type "none", as the fixture
}

TEST_CASE("a full-mode packet has the fixture's layout and round-trips") {
  NavdataWriter writer;
  NavdataDemo demo = sample_demo();
  demo.ctrl_state = make_ctrl_state(CtrlState::kLanded);
  const std::uint32_t time_raw = make_navdata_time(362, 979125);
  const Bytes packet = copy(writer.full_packet(0x4f8000d0u, 9, demo, time_raw));
  CHECK(packet.size() == kFullModePacketBytes);

  Navdata n;
  REQUIRE(decode_navdata(packet, n) == NavdataError::kOk);
  CHECK(n.demo == demo);
  CHECK(ctrl_state_name(n.demo.major()) == "landed");
  REQUIRE(n.has_time);
  CHECK(n.time_s() == Approx(362.979125));  // the fixture's 362 979.125 ms
  REQUIRE(n.tags().size() == 29);
  for (std::uint16_t tag = 0; tag < 28; ++tag) CHECK(n.tags()[tag] == tag);
  CHECK(n.tags()[28] == option_tag::kChecksum);
  CHECK(n.unknown_options == 0);
  CHECK_FALSE(state_bits::has(n.state, state_bits::kNavdataDemo));
  CHECK(state_bits::has(n.state, state_bits::kCommandAck));
}

TEST_CASE("unknown option tags are skipped by their size") {
  NavdataWriter writer;
  writer.begin(kFlyingState, 3);
  const std::uint8_t odd[] = {1, 2, 3, 4, 5, 6, 7};
  REQUIRE(writer.add_block(28, odd));  // firmware 2.4.x tags the SDK does not know
  REQUIRE(writer.add_zero_block(29, 12));
  REQUIRE(writer.add_zero_block(43150, 4));  // seen in ardrone_autonomy#69
  REQUIRE(writer.add_demo(sample_demo()));   // after a block of odd size: unaligned
  const Bytes packet = copy(writer.finish());

  Navdata n;
  REQUIRE(decode_navdata(packet, n) == NavdataError::kOk);
  CHECK(n.unknown_options == 3);
  CHECK(n.demo == sample_demo());
  const std::vector<std::uint16_t> tags(n.tags().begin(), n.tags().end());
  CHECK(tags == std::vector<std::uint16_t>{28, 29, 43150, 0, 0xffff});
  CHECK(option_name(28) == "unknown");
  CHECK(option_name(27) == "zimmu_3000");
  CHECK(option_name(0xffff) == "checksum");
}

TEST_CASE("every malformed packet class returns its reason and is counted") {
  NavdataWriter writer;
  const Bytes demo = copy(writer.demo_packet(kFlyingState, 5, sample_demo()));
  const Bytes boot = copy(writer.bootstrap(0x4f800c10u, 1));
  NavdataCounters counters;
  Navdata n;
  auto check = [&](const Bytes& bytes, NavdataError expected) {
    const NavdataError got = decode_navdata(bytes, n);
    counters.count(got);
    CHECK(to_string(got) == to_string(expected));
  };

  check(demo, NavdataError::kOk);
  check(Bytes(demo.begin(), demo.begin() + 15), NavdataError::kTruncated);
  check(Bytes(demo.begin(), demo.begin() + 18), NavdataError::kTruncated);  // half a block header
  check(Bytes(kMaxNavdataBytes + 1, 0), NavdataError::kOversized);

  Bytes bad_magic = demo;
  bad_magic[0] = 0x87;
  check(bad_magic, NavdataError::kBadMagic);

  Bytes zero_size = demo;  // ardrone_autonomy#69: a zero-size option
  put16(zero_size, 18, 0);
  check(zero_size, NavdataError::kOptionTooSmall);

  Bytes lying = demo;  // the demo block claims more than the packet holds
  put16(lying, 18, 2000);
  check(lying, NavdataError::kOptionOverrun);

  check(Bytes(demo.begin(), demo.end() - 8), NavdataError::kMissingChecksum);  // no checksum block
  check(Bytes(boot.begin(), boot.begin() + 16), NavdataError::kMissingChecksum);

  Bytes cks_size = boot;
  put16(cks_size, 18, 12);
  cks_size.resize(28, 0);
  check(cks_size, NavdataError::kBadChecksumSize);

  Bytes flipped = demo;
  flipped[16 + 8] ^= 0x01;  // battery byte: the sum no longer matches
  check(flipped, NavdataError::kBadChecksum);
  CHECK(n.checksum_stored != n.checksum_computed);
  CHECK_FALSE(n.checksum_ok);
  CHECK(n.sequence == 5);  // the header stays readable for inspect

  Bytes trailing = boot;
  trailing.push_back(0);
  check(trailing, NavdataError::kDataAfterChecksum);

  Bytes short_demo = boot;  // a 20-byte demo block before the checksum
  short_demo.insert(short_demo.begin() + 16, 20, 0);
  put16(short_demo, 18, 20);
  reseal(short_demo);
  check(short_demo, NavdataError::kBadDemoSize);

  CHECK(counters.accepted == 1);
  CHECK(counters.rejected_total() == 12);
  CHECK(counters.rejected_for(NavdataError::kTruncated) == 2);
  CHECK(counters.rejected_for(NavdataError::kMissingChecksum) == 2);
  CHECK(counters.rejected_for(NavdataError::kBadChecksum) == 1);
  CHECK(counters.rejected_for(NavdataError::kOptionOverrun) == 1);
}

TEST_CASE("every truncation of a full packet is rejected") {
  NavdataWriter writer;
  const Bytes full = copy(writer.full_packet(kFlyingState, 1, sample_demo(), 0));
  Navdata n;
  std::set<std::string> reasons;
  for (std::size_t length = 0; length < full.size(); ++length) {
    const NavdataError e = decode_navdata(std::span(full).first(length), n);
    REQUIRE(e != NavdataError::kOk);
    reasons.insert(std::string(to_string(e)));
  }
  CHECK(reasons == std::set<std::string>{"truncated", "option_overrun", "missing_checksum"});
  CHECK(decode_navdata(full, n) == NavdataError::kOk);
}

TEST_CASE("random and mutated packets never break the decoder") {
  std::mt19937 rng(777);
  NavdataWriter writer;
  const std::vector<Bytes> seeds = {
      copy(writer.bootstrap(0x4f800c10u, 1)),
      copy(writer.demo_packet(kFlyingState, 2, sample_demo())),
      copy(writer.full_packet(kFlyingState, 3, sample_demo(), 12345)),
  };
  // Where each seed's block size fields are (walking the valid packets).
  std::vector<std::vector<std::size_t>> size_fields;
  for (const Bytes& seed : seeds) {
    std::vector<std::size_t>& fields = size_fields.emplace_back();
    for (std::size_t at = kNavdataHeaderBytes; at < seed.size();
         at += static_cast<std::size_t>(seed[at + 2] | seed[at + 3] << 8)) {
      fields.push_back(at + 2);
    }
  }
  REQUIRE(size_fields[2].size() == 29);
  NavdataCounters counters;
  Navdata n;
  for (int iteration = 0; iteration < 30000; ++iteration) {
    Bytes packet = seeds[iteration % seeds.size()];
    switch (rng() % 4) {
      case 0:  // flip bytes
        for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k)
          packet[rng() % packet.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
        break;
      case 1: {  // a lying size in one of the blocks, re-sealed so the size is the only defect
        const auto& fields = size_fields[iteration % seeds.size()];
        put16(packet, fields[rng() % fields.size()], static_cast<std::uint16_t>(rng() % 600));
        reseal(packet);
        break;
      }
      case 2:  // random length and bytes behind a valid magic
        packet.assign(rng() % 5000, 0);
        for (auto& b : packet) b = static_cast<std::uint8_t>(rng());
        if (packet.size() >= 4) put32(packet, 0, kNavdataMagic);
        break;
      default:  // cut
        packet.resize(rng() % packet.size());
        break;
    }
    const NavdataError e = decode_navdata(packet, n);
    counters.count(e);
    if (e == NavdataError::kOk) {
      // Accepted only if really consistent.
      REQUIRE(n.checksum_ok);
      REQUIRE(packet.size() >= kBootstrapPacketBytes);
      REQUIRE(n.checksum_stored == navdata_checksum(std::span(packet).first(packet.size() - 8)));
      REQUIRE(n.option_count >= 1);
    }
  }
  CHECK(counters.accepted + counters.rejected_total() == 30000);
  CHECK(counters.rejected_total() > 20000);
}

TEST_CASE("state bits and control states have names") {
  std::set<std::string_view> names;
  std::uint32_t all = 0;
  for (const StateBitName& bit : state_bit_names()) {
    names.insert(bit.name);
    all |= bit.mask;
  }
  CHECK(names.size() == 32);
  CHECK(all == 0xffffffffu);
  CHECK(state_bit_name(6) == "command_ack");
  CHECK(state_bit_name(11) == "navdata_bootstrap");
  CHECK(state_bit_name(30) == "com_watchdog");
  CHECK(state_bit_name(31) == "emergency");
  CHECK(state_bit_name(32).empty());
  CHECK(state_bits::kEmergency == 0x80000000u);
  CHECK(state_bits::kComWatchdog == 0x40000000u);
  CHECK(state_bits::kVbatLow == 0x8000u);

  CHECK(ctrl_state_name(2) == "landed");
  CHECK(ctrl_state_name(3) == "flying");
  CHECK(ctrl_state_name(4) == "hovering");
  CHECK(ctrl_state_name(6) == "taking_off");
  CHECK(ctrl_state_name(8) == "landing");
  CHECK(ctrl_state_name(10) == "unknown");
  CHECK(ctrl_minor_name(3, flying_minor::kNoVision) == "no_vision");
  CHECK(ctrl_minor_name(6, takeoff_minor::kAuto) == "auto");
  CHECK(ctrl_minor_name(8, landing_minor::kOpenLoopFast) == "open_loop_fast");
  CHECK(ctrl_minor_name(4, 14) == "unknown");
  CHECK(ctrl_minor_name(2, 0) == "ok");
  CHECK(is_airborne(static_cast<std::uint16_t>(CtrlState::kHovering)));
  CHECK(is_airborne(static_cast<std::uint16_t>(CtrlState::kTakingOff)));
  CHECK_FALSE(is_airborne(static_cast<std::uint16_t>(CtrlState::kLanded)));
  CHECK_FALSE(is_airborne(static_cast<std::uint16_t>(CtrlState::kLanding)));
}

TEST_CASE("the writer refuses blocks that would not leave room for the checksum") {
  NavdataWriter writer;
  writer.begin(0, 1);
  CHECK_FALSE(writer.add_zero_block(1, 3));  // smaller than a block header
  CHECK(writer.add_zero_block(99, kMaxNavdataBytes - kNavdataHeaderBytes - kChecksumBlockBytes));
  CHECK_FALSE(writer.add_zero_block(99, 4));
  const Bytes packet = copy(writer.finish());
  CHECK(packet.size() == kMaxNavdataBytes);
  Navdata n;
  CHECK(decode_navdata(packet, n) == NavdataError::kOk);
}
