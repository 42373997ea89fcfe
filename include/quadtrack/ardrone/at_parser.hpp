// AT command parser, for the fake drone and quadtrack-inspect.
//
// Splits a datagram into commands and decodes each one. Tolerant of what real
// clients send (docs/protocols/ardrone.md §2, §8): CR or LF terminators, sequence 0, REF without
// the legacy bits, CONFIG without CONFIG_IDS, a trailing comma after the last
// argument ("AT*FTRIM=5,"), unknown command names (LED, PMODE, MISC...: kOther).
// Never throws, never allocates: the command's views point into the datagram,
// which must outlive them. Bounded: at most kMaxAtArguments arguments, and a
// datagram longer than kMaxAtDatagramBytes is rejected as a whole, as the drone does.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "quadtrack/ardrone/at_command.hpp"

namespace quadtrack::ardrone {

inline constexpr std::size_t kMaxAtArguments = 8;  // after the sequence; PCMD_MAG has 7

enum class AtParseStatus : std::uint8_t {
  kOk,                // `command` holds one decoded command
  kEnd,               // no more commands in the datagram
  kDatagramTooLarge,  // > 1024 bytes: the whole datagram is rejected
  kNotAtCommand,      // does not start with "AT*"
  kBadName,           // empty name or not [A-Z0-9_]
  kMissingSequence,   // no '=' or no sequence number
  kBadSequence,       // sequence not a decimal uint32
  kBadInteger,        // an argument is not a decimal int32 (or uint32)
  kBadString,         // unterminated quote, or text after the closing quote
  kTooManyArguments,  // more than kMaxAtArguments
  kWrongArguments,    // a known command with the wrong number or kinds of arguments
  kUnterminated,      // the datagram's last command has no CR/LF
};
inline constexpr std::size_t kAtParseStatusCount = 12;

// "ok", "end", "datagram_too_large", "not_at_command", ... (snake_case).
std::string_view to_string(AtParseStatus status);

struct AtArgument {
  bool is_string = false;
  std::int32_t integer = 0;  // integers (values above INT32_MAX wrap: the bits are kept)
  std::string_view text;     // the raw text; for strings, without the quotes

  std::uint32_t bits() const { return static_cast<std::uint32_t>(integer); }
  float as_float() const { return at_int_to_float(integer); }
};

struct AtCommand {
  AtCommandType type = AtCommandType::kOther;
  std::string_view name;  // "REF", "PCMD", ... as sent
  std::uint32_t sequence = 0;
  std::array<AtArgument, kMaxAtArguments> args{};  // after the sequence
  std::size_t arg_count = 0;
  std::string_view text;  // the whole command without its terminator

  // Typed views. The parser has checked count and kinds for known types, so
  // each accessor is valid when `type` matches (else it returns defaults).
  std::uint32_t ref_ctrl() const;               // kRef
  Pcmd pcmd() const;                            // kPcmd, kPcmdMag (the PCMD part)
  PcmdMag pcmd_mag() const;                     // kPcmdMag (psi 0 for kPcmd)
  std::int32_t calib_device() const;            // kCalib
  std::int32_t ctrl_mode() const;               // kCtrl (compare with CtrlMode)
  std::int32_t ctrl_argument() const;           // kCtrl (0 when omitted)
  std::string_view config_key() const;          // kConfig
  std::string_view config_value() const;        // kConfig
  std::string_view config_session() const;      // kConfigIds
  std::string_view config_profile() const;      // kConfigIds
  std::string_view config_application() const;  // kConfigIds
};

// Parses one command, `text` without its terminator (e.g. "AT*REF=1,290717696").
AtParseStatus parse_at_command(std::string_view text, AtCommand& command);

// Walks a datagram command by command:
//   AtDatagramReader reader(bytes);
//   AtCommand command;
//   for (AtParseStatus s; (s = reader.next(command)) != AtParseStatus::kEnd;)
//     if (s == AtParseStatus::kOk) handle(command); else count(s);
// A malformed command is reported once and skipped; the next call continues
// with the following command. Empty lines (CR LF pairs) and NUL padding are skipped.
class AtDatagramReader {
 public:
  explicit AtDatagramReader(std::span<const std::uint8_t> datagram);
  explicit AtDatagramReader(std::string_view datagram);
  AtParseStatus next(AtCommand& command);

 private:
  std::string_view rest_;
  bool too_large_ = false;
};

// Counts parsed and rejected commands by reason (for the fake drone and inspect).
struct AtCounters {
  std::uint64_t datagrams = 0;
  std::uint64_t commands = 0;                                 // accepted (kOk)
  std::array<std::uint64_t, kAtParseStatusCount> rejected{};  // indexed by AtParseStatus

  // Records one next() result (kEnd is ignored).
  void count(AtParseStatus status);
  std::uint64_t rejected_total() const;
  std::uint64_t rejected_for(AtParseStatus status) const {
    return rejected[static_cast<std::size_t>(status)];
  }
};

}  // namespace quadtrack::ardrone
