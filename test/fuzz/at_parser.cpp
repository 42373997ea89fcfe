// Fuzz target: the AT command parser the fake drone runs on every datagram
// (AtDatagramReader, parse_at_command). Checks that the walk ends and
// every result is counted once, that views stay inside the datagram, that a
// command parses the same from its own text, and that an accepted command of
// a known type re-encoded by AtBatch parses back to the same values.
#include "quadtrack/ardrone/at_parser.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "fuzz_check.hpp"
#include "quadtrack/ardrone/at_encoder.hpp"

namespace {

using namespace quadtrack::ardrone;

bool inside(std::string_view part, std::string_view whole) {
  return part.empty() ||
         (part.data() >= whole.data() && part.data() + part.size() <= whole.data() + whole.size());
}

bool same_args(const AtCommand& a, const AtCommand& b) {
  if (a.arg_count != b.arg_count) return false;
  for (std::size_t i = 0; i < a.arg_count; ++i) {
    if (a.args[i].is_string != b.args[i].is_string || a.args[i].text != b.args[i].text)
      return false;
    if (!a.args[i].is_string && a.args[i].integer != b.args[i].integer) return false;
  }
  return true;
}

bool same_pcmd_bits(const PcmdMag& a, const PcmdMag& b) {
  return a.pcmd.flags == b.pcmd.flags &&
         float_to_at_int(a.pcmd.roll) == float_to_at_int(b.pcmd.roll) &&
         float_to_at_int(a.pcmd.pitch) == float_to_at_int(b.pcmd.pitch) &&
         float_to_at_int(a.pcmd.gaz) == float_to_at_int(b.pcmd.gaz) &&
         float_to_at_int(a.pcmd.yaw) == float_to_at_int(b.pcmd.yaw) &&
         float_to_at_int(a.psi) == float_to_at_int(b.psi) &&
         float_to_at_int(a.psi_accuracy) == float_to_at_int(b.psi_accuracy);
}

bool finite(const PcmdMag& m) {
  const auto ok = [](float v) { return v - v == 0.0f; };
  return ok(m.pcmd.roll) && ok(m.pcmd.pitch) && ok(m.pcmd.gaz) && ok(m.pcmd.yaw) && ok(m.psi) &&
         ok(m.psi_accuracy);
}

// Encodes `c` again (known types); true if the encoder took it.
bool encode(const AtCommand& c, AtBatch& batch) {
  switch (c.type) {
    case AtCommandType::kRef:
      return batch.ref(c.sequence, c.ref_ctrl());
    case AtCommandType::kPcmd:
      return batch.pcmd(c.sequence, c.pcmd());
    case AtCommandType::kPcmdMag:
      return batch.pcmd_mag(c.sequence, c.pcmd_mag());
    case AtCommandType::kFtrim:
      return batch.ftrim(c.sequence);
    case AtCommandType::kCalib:
      return batch.calib(c.sequence, c.calib_device());
    case AtCommandType::kConfig:
      return batch.config(c.sequence, c.config_key(), c.config_value());
    case AtCommandType::kConfigIds:
      return batch.config_ids(c.sequence, c.config_session(), c.config_profile(),
                              c.config_application());
    case AtCommandType::kComwdg:
      return batch.comwdg(c.sequence);
    case AtCommandType::kCtrl:
      return batch.ctrl(c.sequence, static_cast<CtrlMode>(c.ctrl_mode()), c.ctrl_argument());
    case AtCommandType::kOther:
      break;
  }
  return false;
}

bool is_hex8(std::string_view id) {
  if (id.size() != 8) return false;
  for (const char ch : id) {
    const bool hex =
        (ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'f') || (ch >= 'A' && ch <= 'F');
    if (!hex) return false;
  }
  return true;
}

void check_round_trip(const AtCommand& c) {
  AtBatch batch;
  const bool encoded = encode(c, batch);
  if (!encoded) {
    // Refused only where the encoder's contract says so.
    const bool may_refuse =
        c.type == AtCommandType::kOther ||
        (c.type == AtCommandType::kConfigIds &&
         !(is_hex8(c.config_session()) && is_hex8(c.config_profile()) &&
           is_hex8(c.config_application()))) ||
        (c.type == AtCommandType::kConfig &&
         (c.config_key().empty() || c.config_key().find('\0') != std::string_view::npos ||
          c.config_value().find('\0') != std::string_view::npos)) ||
        ((c.type == AtCommandType::kPcmd || c.type == AtCommandType::kPcmdMag) &&
         !finite(c.pcmd_mag())) ||
        c.text.size() + 16 > kMaxAtDatagramBytes;  // a longer spelling may not fit
    FUZZ_CHECK(may_refuse);
    return;
  }
  FUZZ_CHECK(batch.command_count() == 1 && batch.view().back() == '\r');
  AtDatagramReader reader(batch.bytes());
  AtCommand again;
  FUZZ_CHECK(reader.next(again) == AtParseStatus::kOk);
  AtCommand after;
  FUZZ_CHECK(reader.next(after) == AtParseStatus::kEnd);
  FUZZ_CHECK(again.type == c.type && again.sequence == c.sequence);
  FUZZ_CHECK(again.ref_ctrl() == c.ref_ctrl());
  FUZZ_CHECK(same_pcmd_bits(again.pcmd_mag(), c.pcmd_mag()));
  FUZZ_CHECK(again.calib_device() == c.calib_device());
  FUZZ_CHECK(again.ctrl_mode() == c.ctrl_mode() && again.ctrl_argument() == c.ctrl_argument());
  FUZZ_CHECK(again.config_key() == c.config_key() && again.config_value() == c.config_value());
  FUZZ_CHECK(again.config_session() == c.config_session() &&
             again.config_profile() == c.config_profile() &&
             again.config_application() == c.config_application());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view datagram(reinterpret_cast<const char*>(data), size);
  AtDatagramReader reader(std::span<const std::uint8_t>(data, size));
  AtCounters counters;
  ++counters.datagrams;
  std::size_t results = 0;
  AtCommand command;
  for (AtParseStatus status; (status = reader.next(command)) != AtParseStatus::kEnd;) {
    ++results;
    FUZZ_CHECK(results <= size + 1);  // every result consumes input
    FUZZ_CHECK(static_cast<std::size_t>(status) < kAtParseStatusCount);
    FUZZ_CHECK(to_string(status) != "unknown");
    counters.count(status);
    if (status == AtParseStatus::kDatagramTooLarge) {
      FUZZ_CHECK(size > kMaxAtDatagramBytes && results == 1);
      continue;
    }
    FUZZ_CHECK(size <= kMaxAtDatagramBytes);
    FUZZ_CHECK(inside(command.text, datagram));
    FUZZ_CHECK(command.text.find_first_of("\r\n") == std::string_view::npos);
    FUZZ_CHECK(command.arg_count <= kMaxAtArguments);
    if (status != AtParseStatus::kOk) continue;

    FUZZ_CHECK(command.text.starts_with("AT*") && !command.name.empty());
    FUZZ_CHECK(inside(command.name, command.text));
    for (std::size_t i = 0; i < command.arg_count; ++i)
      FUZZ_CHECK(inside(command.args[i].text, command.text));
    AtCommand reparsed;
    FUZZ_CHECK(parse_at_command(command.text, reparsed) == AtParseStatus::kOk);
    FUZZ_CHECK(reparsed.type == command.type && reparsed.name == command.name &&
               reparsed.sequence == command.sequence && same_args(reparsed, command));
    check_round_trip(command);
  }
  FUZZ_CHECK(counters.commands + counters.rejected_total() == results);
  return 0;
}
