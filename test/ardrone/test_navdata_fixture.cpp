// Our decoder against a packet from outside the code under test: a real
// full-mode packet recorded by node-ar-drone (test/data/ardrone/README.md),
// with the values node-ar-drone's own unit test expects for it
// (test/unit/navdata/test-parseNavdata.js of ar-drone 0.3.3).
#include <catch2/catch.hpp>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <vector>

#include "quadtrack/ardrone/navdata.hpp"
#include "quadtrack/ardrone/navdata_state.hpp"

using namespace quadtrack::ardrone;

namespace {

std::vector<std::uint8_t> fixture() {
  std::ifstream in(QUADTRACK_DATA_DIR "/ardrone/navdata-full.bin", std::ios::binary);
  REQUIRE(in.good());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST_CASE("node-ar-drone's real full-mode packet: header and state as its test expects") {
  const auto packet = fixture();
  REQUIRE(packet.size() == 2120);
  Navdata n;
  REQUIRE(decode_navdata(packet, n) == NavdataError::kOk);
  CHECK((n.magic == kNavdataMagic || n.magic == kNavdataMagicAlt));
  // 'parses main payload': these bits are 1, the other 23 are 0.
  namespace sb = state_bits;
  const std::uint32_t expected = sb::kAltitudeControl | sb::kCommandAck | sb::kCamera |
                                 sb::kPicVersion | sb::kAtcodecThread | sb::kNavdataThread |
                                 sb::kVideoThread | sb::kAcqThread | sb::kComWatchdog;
  CHECK(n.state == expected);
  CHECK(n.state == 0x4f8000d0u);
  CHECK_FALSE(n.bootstrap());
  CHECK(n.sequence == 300711);
  CHECK(n.vision_flag == 1);
  CHECK(n.has_checksum);
  CHECK(n.checksum_ok);
  CHECK(n.tags().front() == option_tag::kDemo);
  CHECK(n.tags().back() == option_tag::kChecksum);
  CHECK(n.unknown_options == 0);
}

TEST_CASE("node-ar-drone's real full-mode packet: demo and time blocks as its test expects") {
  Navdata n;
  REQUIRE(decode_navdata(fixture(), n) == NavdataError::kOk);
  REQUIRE(n.has_demo);
  // 'parses demo option'
  CHECK(n.demo.major() == static_cast<std::uint16_t>(CtrlState::kLanded));  // CTRL_LANDED
  CHECK((n.demo.ctrl_state & 0xffffu) == 0);                                // FLYING_OK
  CHECK(n.demo.battery_pct == 50);
  CHECK(n.demo.theta_mdeg / 1000.0 == Approx(2.974).margin(5e-7));  // frontBackDegrees
  CHECK(n.demo.phi_mdeg / 1000.0 == Approx(0.55).margin(5e-7));     // leftRightDegrees
  CHECK(n.demo.psi_mdeg / 1000.0 == Approx(1.933).margin(5e-7));    // clockwiseDegrees
  CHECK(n.demo.altitude_mm == 0);
  CHECK(static_cast<double>(n.demo.vx_mm_s) == 0.0585307739675045);  // float32, exactly
  CHECK(static_cast<double>(n.demo.vy_mm_s) == -0.8817979097366333);
  CHECK(n.demo.vz_mm_s == 0.0f);
  // 'parses time option': 362979.125 ms
  REQUIRE(n.has_time);
  CHECK(n.time_s() * 1000.0 == Approx(362979.125).margin(1e-6));
}

TEST_CASE("node-ar-drone's real full-mode packet: a corrupt byte and a cut checksum are refused") {
  auto corrupt = fixture();
  corrupt[23] = static_cast<std::uint8_t>(corrupt[23] + 1);  // 'detects bad checksum'
  Navdata n;
  CHECK(decode_navdata(corrupt, n) == NavdataError::kBadChecksum);
  auto cut = fixture();
  cut.resize(cut.size() - 8);  // 'no infinite loop when checksum is cut off'
  CHECK(decode_navdata(cut, n) == NavdataError::kMissingChecksum);
}
