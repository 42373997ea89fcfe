#include <catch2/catch.hpp>
#include <clocale>
#include <cmath>
#include <limits>
#include <locale>
#include <sstream>
#include <string>

#include "quadtrack/ardrone/at_encoder.hpp"

using namespace quadtrack::ardrone;

TEST_CASE("floats are sent as the decimal of their int32 bits") {
  // The table of docs/protocols/ardrone.md §2.2.
  CHECK(float_to_at_int(0.0f) == 0);
  CHECK(float_to_at_int(-0.0f) == -2147483648);
  CHECK(float_to_at_int(0.1f) == 1036831949);
  CHECK(float_to_at_int(0.25f) == 1048576000);
  CHECK(float_to_at_int(0.3f) == 1050253722);
  CHECK(float_to_at_int(-0.3f) == -1097229926);
  CHECK(float_to_at_int(0.5f) == 1056964608);
  CHECK(float_to_at_int(-0.5f) == -1090519040);
  CHECK(float_to_at_int(0.75f) == 1061158912);
  CHECK(float_to_at_int(-0.8f) == -1085485875);
  CHECK(float_to_at_int(1.0f) == 1065353216);
  CHECK(float_to_at_int(-1.0f) == -1082130432);
  CHECK(at_int_to_float(-1097229926) == -0.3f);
  CHECK(std::signbit(at_int_to_float(-2147483648)));
}

TEST_CASE("REF values are the documented words") {
  CHECK(ref_bits::kLand == 290717696u);
  CHECK(ref_bits::kFly == 290718208u);
  CHECK(ref_bits::kEmergencyPulse == 290717952u);
  CHECK(ref_bits::make(false, false) == 290717696u);
  CHECK(ref_bits::make(true, false) == 290718208u);
  CHECK(ref_bits::make(false, true) == 290717952u);
  CHECK(ref_bits::kTakeoff == 512u);
  CHECK(ref_bits::kEmergency == 256u);

  AtBatch batch;
  REQUIRE(batch.ref(1, ref_bits::kLand));
  CHECK(batch.view() == "AT*REF=1,290717696\r");
  batch.clear();
  REQUIRE(batch.ref(2, ref_bits::kFly));
  CHECK(batch.view() == "AT*REF=2,290718208\r");
  batch.clear();
  REQUIRE(batch.ref(3, ref_bits::kEmergencyPulse));
  CHECK(batch.view() == "AT*REF=3,290717952\r");
}

TEST_CASE("REF and PCMD pack into one datagram byte for byte") {
  AtBatch batch;
  Pcmd forward;
  forward.flags = pcmd_flags::kProgressive;
  forward.pitch = -0.3f;
  REQUIRE(batch.ref(5, ref_bits::kFly));
  REQUIRE(batch.pcmd(6, forward));
  const std::string expected = "AT*REF=5,290718208\rAT*PCMD=6,1,0,-1097229926,0,0\r";
  CHECK(batch.command_count() == 2);
  REQUIRE(batch.size() == expected.size());
  const auto bytes = batch.bytes();
  CHECK(std::string(bytes.begin(), bytes.end()) == expected);

  // Hover is flag 0 with four zeros, as node-ar-drone sends it when idle.
  batch.clear();
  REQUIRE(batch.pcmd(7, Pcmd::hover()));
  CHECK(batch.view() == "AT*PCMD=7,0,0,0,0,0\r");
}

TEST_CASE("every command type has its documented syntax") {
  AtBatch batch;
  PcmdMag mag;
  mag.pcmd = {pcmd_flags::kProgressive | pcmd_flags::kAbsolute, 0.5f, -0.5f, 0.25f, 1.0f};
  mag.psi = -1.0f;
  mag.psi_accuracy = 0.1f;
  REQUIRE(batch.pcmd_mag(1, mag));
  REQUIRE(batch.ftrim(2));
  REQUIRE(batch.calib(3, 0));
  REQUIRE(batch.config(4, "general:navdata_demo", ConfigValue::boolean(true)));
  REQUIRE(batch.config_ids(5, "71ca1641", "00000000", "1da978de"));
  REQUIRE(batch.comwdg(6));
  REQUIRE(batch.ctrl(7, CtrlMode::kAck));
  REQUIRE(batch.ctrl(8, CtrlMode::kConfigGet, 0));
  CHECK(batch.view() ==
        "AT*PCMD_MAG=1,5,1056964608,-1090519040,1048576000,1065353216,-1082130432,1036831949\r"
        "AT*FTRIM=2\r"
        "AT*CALIB=3,0\r"
        "AT*CONFIG=4,\"general:navdata_demo\",\"TRUE\"\r"
        "AT*CONFIG_IDS=5,\"71ca1641\",\"00000000\",\"1da978de\"\r"
        "AT*COMWDG=6\r"
        "AT*CTRL=7,5,0\r"
        "AT*CTRL=8,4,0\r");
  CHECK(batch.command_count() == 8);
}

TEST_CASE("config values are C-formatted text") {
  CHECK(ConfigValue::boolean(false).view() == "FALSE");
  CHECK(ConfigValue::integer(3000).view() == "3000");
  CHECK(ConfigValue::integer(-1).view() == "-1");
  CHECK(ConfigValue::real(0.2094).view() == "0.2094");
  CHECK(ConfigValue::real(0.25).view() == "0.25");
  CHECK(ConfigValue::real(1000.0).view() == "1000");
  CHECK(ConfigValue::real(5.2).view() == "5.2");
  CHECK(ConfigValue::text("-all").view() == "-all");
  CHECK_FALSE(ConfigValue::real(std::numeric_limits<double>::quiet_NaN()).valid());
  CHECK_FALSE(ConfigValue::real(std::numeric_limits<double>::infinity()).valid());
  CHECK_FALSE(ConfigValue::real(1e300).valid());  // too long for fixed notation in 64 chars
  CHECK_FALSE(ConfigValue::text("a\"b").valid());
  CHECK_FALSE(ConfigValue::text(std::string(65, 'x')).valid());

  AtBatch batch;
  CHECK_FALSE(batch.config(1, "control:euler_angle_max", ConfigValue::real(NAN)));
  REQUIRE(batch.config(1, "control:euler_angle_max", ConfigValue::real(0.2094)));
  CHECK(batch.view() == "AT*CONFIG=1,\"control:euler_angle_max\",\"0.2094\"\r");
}

namespace {
struct CommaDecimal : std::numpunct<char> {
  char do_decimal_point() const override { return ','; }
  char do_thousands_sep() const override { return '.'; }
  std::string do_grouping() const override { return "\3"; }
};

std::string encode_sample() {
  AtBatch batch;
  batch.ref(1000000, ref_bits::kFly);
  batch.pcmd(1000001, Pcmd{pcmd_flags::kProgressive, 0.1f, -0.8f, 0.75f, -1.0f});
  batch.config(1000002, "control:euler_angle_max", ConfigValue::real(0.2094));
  batch.config(1000003, "control:altitude_max", ConfigValue::integer(3000));
  return std::string(batch.view());
}
}  // namespace

TEST_CASE("output does not depend on the process locale") {
  const std::string reference = encode_sample();
  REQUIRE(reference.find("\"0.2094\"") != std::string::npos);

  const std::locale previous =
      std::locale::global(std::locale(std::locale::classic(), new CommaDecimal));
  // Also switch the C library's LC_NUMERIC if a comma locale is installed.
  const char* c_locale = nullptr;
  for (const char* name : {"de_DE.UTF-8", "fr_FR.UTF-8", "de_DE.utf8", "fr_FR.utf8"}) {
    if ((c_locale = std::setlocale(LC_NUMERIC, name)) != nullptr) break;
  }
  std::ostringstream stream;  // proves the comma locale is in effect for iostreams
  stream << 0.25 << ' ' << 1000000;
  CHECK(stream.str() == "0,25 1.000.000");
  const std::string under_comma_locale = encode_sample();
  std::setlocale(LC_NUMERIC, "C");
  std::locale::global(previous);
  CHECK(under_comma_locale == reference);
}

TEST_CASE("a batch never exceeds 1024 bytes and refuses what does not fit") {
  AtBatch batch;
  const Pcmd p{pcmd_flags::kProgressive, -0.3f, -0.3f, -0.3f, -0.3f};
  std::uint32_t seq = 1000000;
  int accepted = 0;
  while (batch.pcmd(seq, p)) {
    ++seq;
    ++accepted;
  }
  // "AT*PCMD=1000000,1,-1097229926,-1097229926,-1097229926,-1097229926\r" is 66 bytes.
  CHECK(accepted == 15);
  CHECK(batch.size() == 15 * 66);
  const std::string before(batch.view());
  CHECK_FALSE(batch.pcmd(seq, p));  // a 16th does not fit in the 34 bytes left
  CHECK(batch.view() == before);
  CHECK(batch.command_count() == 15);
  CHECK(batch.ref(seq, ref_bits::kFly));  // "AT*REF=1000015,290718208\r": 25 bytes do
  CHECK(batch.size() == 15 * 66 + 25);
  CHECK_FALSE(batch.ref(seq + 1, ref_bits::kFly));  // 9 bytes left
  CHECK(batch.size() == 1015);
  CHECK(batch.remaining() == 9);

  // Exactly 1024 bytes fit; 1025 do not.
  const std::string shell = "AT*CONFIG=1,\"k\",\"\"\r";
  const std::string fill(AtBatch::kCapacity - shell.size(), 'x');
  batch.clear();
  REQUIRE(batch.config(1, "k", fill));
  CHECK(batch.size() == 1024);
  batch.clear();
  CHECK_FALSE(batch.config(1, "k", fill + "x"));
  CHECK(batch.empty());
}

TEST_CASE("the encoder refuses arguments it cannot send correctly") {
  AtBatch batch;
  CHECK_FALSE(batch.pcmd(1, Pcmd{1, std::numeric_limits<float>::quiet_NaN(), 0, 0, 0}));
  CHECK_FALSE(batch.pcmd(1, Pcmd{1, 0, std::numeric_limits<float>::infinity(), 0, 0}));
  CHECK_FALSE(batch.config(1, "general:\"x", "TRUE"));
  CHECK_FALSE(batch.config(1, "general:x", "A\rAT*REF=2,0"));  // no command injection
  CHECK_FALSE(batch.config(1, "", "TRUE"));
  CHECK_FALSE(batch.config_ids(1, "71ca164", "00000000", "1da978de"));   // 7 digits
  CHECK_FALSE(batch.config_ids(1, "71ca164g", "00000000", "1da978de"));  // not hex
  CHECK(batch.empty());
  CHECK(batch.command_count() == 0);
}
