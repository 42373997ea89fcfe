#include "quadtrack/ardrone/at_parser.hpp"

namespace quadtrack::ardrone {
namespace detail {
namespace {

bool is_name_char(char c) { return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_terminator(char c) { return c == '\r' || c == '\n'; }

AtCommandType type_of(std::string_view name) {
  constexpr AtCommandType kKnown[] = {
      AtCommandType::kRef,       AtCommandType::kPcmd,   AtCommandType::kPcmdMag,
      AtCommandType::kFtrim,     AtCommandType::kCalib,  AtCommandType::kConfig,
      AtCommandType::kConfigIds, AtCommandType::kComwdg, AtCommandType::kCtrl};
  for (const AtCommandType type : kKnown) {
    if (name == to_string(type)) return type;
  }
  return AtCommandType::kOther;
}

// Decimal digits only, up to `max`; false on anything else or overflow.
bool parse_unsigned(std::string_view text, std::uint64_t max, std::uint64_t& value) {
  if (text.empty() || text.size() > 20) return false;
  value = 0;
  for (const char c : text) {
    if (!is_digit(c)) return false;
    value = value * 10 + static_cast<std::uint64_t>(c - '0');
    if (value > max) return false;
  }
  return true;
}

// An int32 in [-2^31, 2^32 - 1]: some clients print the float bits unsigned.
bool parse_integer(std::string_view text, std::int32_t& value) {
  const bool negative = !text.empty() && text.front() == '-';
  if (negative) text.remove_prefix(1);
  std::uint64_t magnitude = 0;
  if (!parse_unsigned(text, negative ? 0x80000000ull : 0xffffffffull, magnitude)) return false;
  const std::uint32_t bits =
      negative ? static_cast<std::uint32_t>(0u - static_cast<std::uint32_t>(magnitude))
               : static_cast<std::uint32_t>(magnitude);
  value = static_cast<std::int32_t>(bits);
  return true;
}

bool all_of_kind(const AtCommand& command, bool strings) {
  for (std::size_t i = 0; i < command.arg_count; ++i) {
    if (command.args[i].is_string != strings) return false;
  }
  return true;
}

bool shape_ok(const AtCommand& c) {
  const std::size_t n = c.arg_count;
  switch (c.type) {
    case AtCommandType::kRef:
      return n == 1 && all_of_kind(c, false);
    case AtCommandType::kPcmd:
      return n == 5 && all_of_kind(c, false);
    case AtCommandType::kPcmdMag:
      return n == 7 && all_of_kind(c, false);
    case AtCommandType::kFtrim:
      return n == 0;
    case AtCommandType::kCalib:
      return n == 1 && all_of_kind(c, false);
    case AtCommandType::kConfig:
      return n == 2 && all_of_kind(c, true);
    case AtCommandType::kConfigIds:
      return n == 3 && all_of_kind(c, true);
    case AtCommandType::kComwdg:
      return n == 0;
    case AtCommandType::kCtrl:
      return (n == 1 || n == 2) && all_of_kind(c, false);
    case AtCommandType::kOther:
      return true;
  }
  return false;
}

}  // namespace
}  // namespace detail

std::string_view to_string(AtParseStatus status) {
  switch (status) {
    case AtParseStatus::kOk:
      return "ok";
    case AtParseStatus::kEnd:
      return "end";
    case AtParseStatus::kDatagramTooLarge:
      return "datagram_too_large";
    case AtParseStatus::kNotAtCommand:
      return "not_at_command";
    case AtParseStatus::kBadName:
      return "bad_name";
    case AtParseStatus::kMissingSequence:
      return "missing_sequence";
    case AtParseStatus::kBadSequence:
      return "bad_sequence";
    case AtParseStatus::kBadInteger:
      return "bad_integer";
    case AtParseStatus::kBadString:
      return "bad_string";
    case AtParseStatus::kTooManyArguments:
      return "too_many_arguments";
    case AtParseStatus::kWrongArguments:
      return "wrong_arguments";
    case AtParseStatus::kUnterminated:
      return "unterminated";
  }
  return "unknown";
}

AtParseStatus parse_at_command(std::string_view text, AtCommand& command) {
  using namespace detail;
  command = AtCommand{};
  command.text = text;
  if (!text.starts_with("AT*")) return AtParseStatus::kNotAtCommand;
  std::string_view rest = text.substr(3);

  std::size_t i = 0;
  while (i < rest.size() && rest[i] != '=') ++i;
  command.name = rest.substr(0, i);
  if (command.name.empty()) return AtParseStatus::kBadName;
  for (const char c : command.name) {
    if (!is_name_char(c)) return AtParseStatus::kBadName;
  }
  command.type = type_of(command.name);
  if (i == rest.size()) return AtParseStatus::kMissingSequence;
  rest.remove_prefix(i + 1);

  i = 0;
  while (i < rest.size() && rest[i] != ',') ++i;
  if (i == 0) return AtParseStatus::kMissingSequence;
  std::uint64_t sequence = 0;
  if (!parse_unsigned(rest.substr(0, i), 0xffffffffull, sequence)) {
    return AtParseStatus::kBadSequence;
  }
  command.sequence = static_cast<std::uint32_t>(sequence);
  rest.remove_prefix(i);

  // Each remaining argument starts with ','. A lone trailing ',' is tolerated
  // ("AT*FTRIM=5,\r" and "AT*CALIB=5,0,\r" are what several clients send).
  while (!rest.empty()) {
    rest.remove_prefix(1);  // the ','
    if (rest.empty()) break;
    if (command.arg_count == kMaxAtArguments) return AtParseStatus::kTooManyArguments;
    AtArgument& arg = command.args[command.arg_count];
    if (rest.front() == '"') {
      const std::size_t close = rest.find('"', 1);
      if (close == std::string_view::npos) return AtParseStatus::kBadString;
      if (close + 1 < rest.size() && rest[close + 1] != ',') return AtParseStatus::kBadString;
      arg.is_string = true;
      arg.text = rest.substr(1, close - 1);
      rest.remove_prefix(close + 1);
    } else {
      i = 0;
      while (i < rest.size() && rest[i] != ',') ++i;
      arg.text = rest.substr(0, i);
      if (!parse_integer(arg.text, arg.integer)) return AtParseStatus::kBadInteger;
      rest.remove_prefix(i);
    }
    ++command.arg_count;
  }
  return shape_ok(command) ? AtParseStatus::kOk : AtParseStatus::kWrongArguments;
}

AtDatagramReader::AtDatagramReader(std::span<const std::uint8_t> datagram)
    : AtDatagramReader(
          std::string_view(reinterpret_cast<const char*>(datagram.data()), datagram.size())) {}

AtDatagramReader::AtDatagramReader(std::string_view datagram)
    : rest_(datagram), too_large_(datagram.size() > kMaxAtDatagramBytes) {}

AtParseStatus AtDatagramReader::next(AtCommand& command) {
  if (too_large_) {  // reported once, then the datagram is done
    too_large_ = false;
    rest_ = {};
    command = AtCommand{};
    return AtParseStatus::kDatagramTooLarge;
  }
  std::size_t start = 0;
  while (start < rest_.size() && (detail::is_terminator(rest_[start]) || rest_[start] == '\0')) {
    ++start;
  }
  rest_.remove_prefix(start);
  if (rest_.empty()) return AtParseStatus::kEnd;
  std::size_t end = 0;
  while (end < rest_.size() && !detail::is_terminator(rest_[end])) ++end;
  const std::string_view text = rest_.substr(0, end);
  const bool terminated = end < rest_.size();
  rest_.remove_prefix(terminated ? end + 1 : end);
  const AtParseStatus status = parse_at_command(text, command);
  if (!terminated) return AtParseStatus::kUnterminated;  // a command must not be split
  return status;
}

void AtCounters::count(AtParseStatus status) {
  if (status == AtParseStatus::kEnd) return;
  if (status == AtParseStatus::kOk) {
    ++commands;
    return;
  }
  ++rejected[static_cast<std::size_t>(status)];
}

std::uint64_t AtCounters::rejected_total() const {
  std::uint64_t total = 0;
  for (const std::uint64_t n : rejected) total += n;
  return total;
}

// Typed views: the parser checked the shape of known types.
std::uint32_t AtCommand::ref_ctrl() const {
  return type == AtCommandType::kRef ? args[0].bits() : 0;
}

Pcmd AtCommand::pcmd() const {
  if (type != AtCommandType::kPcmd && type != AtCommandType::kPcmdMag) return Pcmd{};
  return Pcmd{args[0].bits(), args[1].as_float(), args[2].as_float(), args[3].as_float(),
              args[4].as_float()};
}

PcmdMag AtCommand::pcmd_mag() const {
  PcmdMag mag;
  mag.pcmd = pcmd();
  if (type == AtCommandType::kPcmdMag) {
    mag.psi = args[5].as_float();
    mag.psi_accuracy = args[6].as_float();
  }
  return mag;
}

std::int32_t AtCommand::calib_device() const {
  return type == AtCommandType::kCalib ? args[0].integer : 0;
}
std::int32_t AtCommand::ctrl_mode() const {
  return type == AtCommandType::kCtrl ? args[0].integer : 0;
}
std::int32_t AtCommand::ctrl_argument() const {
  return type == AtCommandType::kCtrl && arg_count > 1 ? args[1].integer : 0;
}
std::string_view AtCommand::config_key() const {
  return type == AtCommandType::kConfig ? args[0].text : std::string_view{};
}
std::string_view AtCommand::config_value() const {
  return type == AtCommandType::kConfig ? args[1].text : std::string_view{};
}
std::string_view AtCommand::config_session() const {
  return type == AtCommandType::kConfigIds ? args[0].text : std::string_view{};
}
std::string_view AtCommand::config_profile() const {
  return type == AtCommandType::kConfigIds ? args[1].text : std::string_view{};
}
std::string_view AtCommand::config_application() const {
  return type == AtCommandType::kConfigIds ? args[2].text : std::string_view{};
}

}  // namespace quadtrack::ardrone
