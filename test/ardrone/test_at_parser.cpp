#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "quadtrack/ardrone/at_encoder.hpp"
#include "quadtrack/ardrone/at_parser.hpp"

using namespace std::string_literals;

using namespace quadtrack::ardrone;

namespace {
// All results of reading a datagram, in order.
struct Parsed {
  std::vector<AtCommand> commands;
  std::vector<AtParseStatus> errors;
};
Parsed parse_all(std::string_view datagram, AtCounters* counters = nullptr) {
  Parsed parsed;
  AtDatagramReader reader(datagram);
  AtCommand command;
  for (AtParseStatus s; (s = reader.next(command)) != AtParseStatus::kEnd;) {
    if (counters != nullptr) counters->count(s);
    if (s == AtParseStatus::kOk) {
      parsed.commands.push_back(command);
    } else {
      parsed.errors.push_back(s);
    }
  }
  return parsed;
}
}  // namespace

TEST_CASE("encoder output parses back to the same commands") {
  AtBatch batch;
  PcmdMag mag;
  mag.pcmd = {pcmd_flags::kProgressive, 0.1f, -0.8f, 0.75f, -0.0f};
  mag.psi = 0.5f;
  mag.psi_accuracy = 0.25f;
  REQUIRE(batch.ref(1, ref_bits::kFly));
  REQUIRE(batch.pcmd(2, Pcmd{pcmd_flags::kProgressive, 0.3f, -0.3f, 1.0f, -1.0f}));
  REQUIRE(batch.pcmd_mag(3, mag));
  REQUIRE(batch.ftrim(4));
  REQUIRE(batch.calib(5, 0));
  REQUIRE(batch.config_ids(6, "71ca1641", "00000000", "1da978de"));
  REQUIRE(batch.config(7, "control:altitude_max", ConfigValue::integer(3000)));
  REQUIRE(batch.comwdg(8));
  REQUIRE(batch.ctrl(9, CtrlMode::kAck));

  const Parsed parsed = parse_all(batch.view());
  REQUIRE(parsed.errors.empty());
  REQUIRE(parsed.commands.size() == 9);
  const auto& c = parsed.commands;
  for (std::size_t i = 0; i < c.size(); ++i) CHECK(c[i].sequence == i + 1);

  CHECK(c[0].type == AtCommandType::kRef);
  CHECK(c[0].ref_ctrl() == 290718208u);
  CHECK(c[1].type == AtCommandType::kPcmd);
  CHECK(c[1].pcmd() == Pcmd{1, 0.3f, -0.3f, 1.0f, -1.0f});
  CHECK(c[2].type == AtCommandType::kPcmdMag);
  CHECK(c[2].pcmd_mag() == mag);
  CHECK(std::signbit(c[2].pcmd().yaw));  // -0.0 survives
  CHECK(c[3].type == AtCommandType::kFtrim);
  CHECK(c[3].arg_count == 0);
  CHECK(c[4].type == AtCommandType::kCalib);
  CHECK(c[4].calib_device() == 0);
  CHECK(c[5].type == AtCommandType::kConfigIds);
  CHECK(c[5].config_session() == "71ca1641");
  CHECK(c[5].config_profile() == "00000000");
  CHECK(c[5].config_application() == "1da978de");
  CHECK(c[6].type == AtCommandType::kConfig);
  CHECK(c[6].config_key() == "control:altitude_max");
  CHECK(c[6].config_value() == "3000");
  CHECK(c[7].type == AtCommandType::kComwdg);
  CHECK(c[8].type == AtCommandType::kCtrl);
  CHECK(c[8].ctrl_mode() == static_cast<int>(CtrlMode::kAck));
  CHECK(c[8].ctrl_argument() == 0);
  CHECK(c[8].text == "AT*CTRL=9,5,0");
}

TEST_CASE("what node-ar-drone 0.3.3 sends is accepted") {
  // Sequence from 0, REF without the legacy bits, -0.0 as -2147483648, CONFIG without ids.
  const Parsed parsed = parse_all(
      "AT*CTRL=0,5,0\r"
      "AT*REF=1,0\rAT*PCMD=2,0,0,0,0,0\r"
      "AT*REF=3,512\rAT*PCMD=4,1,0,-2147483648,0,0\r"
      "AT*PCMD=5,1,0,-1097229926,0,0\r"
      "AT*CONFIG=6,\"general:navdata_demo\",\"TRUE\"\r");
  REQUIRE(parsed.errors.empty());
  REQUIRE(parsed.commands.size() == 7);
  CHECK(parsed.commands[0].sequence == 0);
  CHECK(parsed.commands[0].ctrl_mode() == 5);
  CHECK(parsed.commands[1].ref_ctrl() == 0u);
  CHECK(parsed.commands[2].pcmd().is_hover());
  CHECK((parsed.commands[3].ref_ctrl() & ref_bits::kTakeoff) != 0);
  const Pcmd minus_zero = parsed.commands[4].pcmd();
  CHECK(minus_zero.pitch == 0.0f);
  CHECK(std::signbit(minus_zero.pitch));
  CHECK(parsed.commands[5].pcmd().pitch == -0.3f);  // front(0.3)
  CHECK(parsed.commands[6].config_value() == "TRUE");
}

TEST_CASE("terminators - trailing commas and unknown commands are tolerated") {
  // Named: the parsed commands view into it.
  const std::string datagram =
      "AT*FTRIM=1,\r"           // ARDroneLib-style trailing comma
      "AT*CALIB=2,0,\n"         // LF terminator
      "AT*REF=3,290717696\r\n"  // CR LF: the empty line is skipped
      "AT*PMODE=4,2\r"          // sent by ARDroneTool at start-up
      "AT*MISC=5,2,20,2000,3000\r"
      "AT*PCMD=6,1,0,3197737370,0,0\r"  // float bits printed unsigned (-0.3)
      "AT*CTRL=7,5\r"                   // third number omitted
      "\0\0\0"s;
  const Parsed parsed = parse_all(datagram);
  REQUIRE(parsed.errors.empty());
  REQUIRE(parsed.commands.size() == 7);
  CHECK(parsed.commands[0].type == AtCommandType::kFtrim);
  CHECK(parsed.commands[1].calib_device() == 0);
  CHECK(parsed.commands[2].ref_ctrl() == ref_bits::kLand);
  CHECK(parsed.commands[3].type == AtCommandType::kOther);
  CHECK(parsed.commands[3].name == "PMODE");
  CHECK(parsed.commands[4].arg_count == 4);
  CHECK(parsed.commands[4].args[3].integer == 3000);
  CHECK(parsed.commands[5].pcmd().pitch == -0.3f);
  CHECK(parsed.commands[6].ctrl_mode() == 5);
  CHECK(parsed.commands[6].ctrl_argument() == 0);
}

TEST_CASE("every malformed command gets its reason and is counted") {
  struct Case {
    std::string text;
    AtParseStatus expected;
  };
  const std::vector<Case> cases = {
      {"XX*REF=1,0\r", AtParseStatus::kNotAtCommand},
      {"AT*=1,0\r", AtParseStatus::kBadName},
      {"AT*re f=1,0\r", AtParseStatus::kBadName},
      {"AT*REF\r", AtParseStatus::kMissingSequence},
      {"AT*REF=,0\r", AtParseStatus::kMissingSequence},
      {"AT*REF=-1,0\r", AtParseStatus::kBadSequence},
      {"AT*REF=4294967296,0\r", AtParseStatus::kBadSequence},
      {"AT*REF=1,29x\r", AtParseStatus::kBadInteger},
      {"AT*REF=1,4294967296\r", AtParseStatus::kBadInteger},
      {"AT*PCMD=1,1,,0,0,0\r", AtParseStatus::kBadInteger},
      {"AT*PCMD=1,1,-2147483649,0,0,0\r", AtParseStatus::kBadInteger},
      {"AT*CONFIG=1,\"general:navdata_demo,\"TRUE\"\r", AtParseStatus::kBadString},
      {"AT*CONFIG=1,\"a\"b,\"TRUE\"\r", AtParseStatus::kBadString},
      {"AT*MISC=1,1,2,3,4,5,6,7,8,9\r", AtParseStatus::kTooManyArguments},
      {"AT*REF=1\r", AtParseStatus::kWrongArguments},
      {"AT*PCMD=1,1,0,0,0\r", AtParseStatus::kWrongArguments},
      {"AT*CONFIG=1,\"general:navdata_demo\",1\r", AtParseStatus::kWrongArguments},
      {"AT*CONFIG_IDS=1,\"a\",\"b\"\r", AtParseStatus::kWrongArguments},
      {"AT*COMWDG=1,5\r", AtParseStatus::kWrongArguments},
      {"AT*REF=1,290717696", AtParseStatus::kUnterminated},
  };
  AtCounters counters;
  for (const Case& c : cases) {
    INFO(c.text);
    // Each bad command sits between two good ones: only it is lost.
    const std::string datagram =
        "AT*COMWDG=1\r" + c.text +
        (c.expected == AtParseStatus::kUnterminated ? "" : "AT*COMWDG=3\r");
    const Parsed parsed = parse_all(datagram, &counters);
    REQUIRE(parsed.errors.size() == 1);
    CHECK(parsed.errors[0] == c.expected);
    CHECK(parsed.commands.size() == (c.expected == AtParseStatus::kUnterminated ? 1u : 2u));
  }
  CHECK(counters.rejected_total() == cases.size());
  CHECK(counters.rejected_for(AtParseStatus::kBadInteger) == 4);
  CHECK(counters.rejected_for(AtParseStatus::kWrongArguments) == 5);
  CHECK(counters.rejected_for(AtParseStatus::kUnterminated) == 1);
  CHECK(counters.commands == 2 * cases.size() - 1);
  CHECK(to_string(AtParseStatus::kBadString) == "bad_string");
}

TEST_CASE("a datagram over 1024 bytes is rejected as a whole") {
  std::string datagram;
  while (datagram.size() <= kMaxAtDatagramBytes) datagram += "AT*COMWDG=1\r";
  AtCounters counters;
  const Parsed parsed = parse_all(datagram, &counters);
  CHECK(parsed.commands.empty());
  REQUIRE(parsed.errors.size() == 1);
  CHECK(parsed.errors[0] == AtParseStatus::kDatagramTooLarge);
  CHECK(counters.rejected_for(AtParseStatus::kDatagramTooLarge) == 1);

  datagram.resize(1020);  // 85 whole commands of 12 bytes
  CHECK(parse_all(datagram).commands.size() == 85);
}

TEST_CASE("random and mutated datagrams never break the parser") {
  std::mt19937 rng(20240601);
  AtBatch batch;
  batch.ref(1, ref_bits::kFly);
  batch.pcmd(2, Pcmd{1, 0.3f, -0.3f, 0.1f, -0.1f});
  batch.config_ids(3, "71ca1641", "00000000", "1da978de");
  batch.config(4, "control:euler_angle_max", ConfigValue::real(0.2094));
  batch.pcmd_mag(5, PcmdMag{});
  const std::string valid(batch.view());
  const std::string alphabet = "AT*=,\"\r\n-0123456789REFPCMD_CONFIG\0\xff"s;

  std::uniform_int_distribution<int> byte(0, 255);
  std::uint64_t ok = 0, rejected = 0;
  for (int iteration = 0; iteration < 20000; ++iteration) {
    std::string datagram = valid;
    const int mode = iteration % 3;
    if (mode == 0) {  // flip a few bytes
      for (int k = 0; k < 1 + iteration % 4; ++k) {
        datagram[rng() % datagram.size()] = static_cast<char>(byte(rng));
      }
    } else if (mode == 1) {  // protocol-ish noise
      datagram.resize(rng() % 1100);
      for (char& c : datagram) c = alphabet[rng() % alphabet.size()];
    } else {  // cut or splice
      datagram = datagram.substr(rng() % datagram.size()) + valid.substr(0, rng() % valid.size());
    }
    AtDatagramReader reader(datagram);
    AtCommand command;
    int steps = 0;
    for (AtParseStatus s; (s = reader.next(command)) != AtParseStatus::kEnd; ++steps) {
      REQUIRE(steps <= static_cast<int>(datagram.size()));  // always makes progress
      REQUIRE(command.arg_count <= kMaxAtArguments);
      if (s == AtParseStatus::kOk) {
        ++ok;
        // Views point into the datagram.
        REQUIRE(command.text.data() >= datagram.data());
        REQUIRE(command.text.data() + command.text.size() <= datagram.data() + datagram.size());
      } else {
        ++rejected;
      }
    }
  }
  CHECK(ok > 1000);  // the mutations leave many commands intact
  CHECK(rejected > 1000);
}
