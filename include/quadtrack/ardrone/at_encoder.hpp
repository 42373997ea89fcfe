// AT command encoder: packs commands into one datagram of at most 1024 bytes.
//
// The batch is a fixed buffer (no allocation). Every append takes the sequence
// number from the caller - the session is the one owner of the counter - and
// either writes the whole command or, if it does not fit or an argument is not
// encodable, returns false and leaves the batch unchanged (the caller should
// then not consume that sequence number). Numbers are written with
// std::to_chars, so the process locale never changes the bytes.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "quadtrack/ardrone/at_command.hpp"

namespace quadtrack::ardrone {

// A CONFIG value as the drone expects it: TRUE/FALSE, a decimal integer, or a
// decimal number with a '.' (never a locale's ','), in fixed notation.
class ConfigValue {
 public:
  static constexpr std::size_t kCapacity = 64;
  static ConfigValue boolean(bool value);          // "TRUE" / "FALSE"
  static ConfigValue integer(std::int64_t value);  // "3000"
  // Shortest text that reads back to the same double: 0.2094 -> "0.2094",
  // 1000.0 -> "1000". Non-finite values give an empty (invalid) value.
  static ConfigValue real(double value);
  // Any text (e.g. an id "-all"); longer than kCapacity or containing '"',
  // CR or LF gives an empty (invalid) value.
  static ConfigValue text(std::string_view value);

  std::string_view view() const { return {data_.data(), size_}; }
  bool valid() const { return valid_; }

 private:
  std::array<char, kCapacity> data_{};
  std::size_t size_ = 0;
  bool valid_ = false;
};

class AtBatch {
 public:
  static constexpr std::size_t kCapacity = kMaxAtDatagramBytes;

  // AT*REF=seq,ctrl (ctrl from ref_bits).
  bool ref(std::uint32_t seq, std::uint32_t ctrl);
  // AT*PCMD=seq,flags,roll,pitch,gaz,yaw. Refuses non-finite values.
  bool pcmd(std::uint32_t seq, const Pcmd& pcmd);
  // AT*PCMD_MAG=seq,flags,roll,pitch,gaz,yaw,psi,psi_accuracy. Refuses non-finite values.
  bool pcmd_mag(std::uint32_t seq, const PcmdMag& pcmd);
  // AT*FTRIM=seq (only on the ground, docs/protocols/ardrone.md §3.4).
  bool ftrim(std::uint32_t seq);
  // AT*CALIB=seq,device (0 = magnetometer; only in flight).
  bool calib(std::uint32_t seq, std::int32_t device = 0);
  // AT*CONFIG=seq,"key","value". Refuses keys/values containing '"', CR or LF.
  bool config(std::uint32_t seq, std::string_view key, std::string_view value);
  bool config(std::uint32_t seq, std::string_view key, const ConfigValue& value);
  // AT*CONFIG_IDS=seq,"session","profile","application" (8 hex digits each).
  // Refuses ids that are not exactly 8 hex digits.
  bool config_ids(std::uint32_t seq, std::string_view session, std::string_view profile,
                  std::string_view application);
  // AT*COMWDG=seq (clears navdata state bit 30).
  bool comwdg(std::uint32_t seq);
  // AT*CTRL=seq,mode,argument (CTRL 5,0 acknowledges a CONFIG).
  bool ctrl(std::uint32_t seq, CtrlMode mode, std::int32_t argument = 0);

  void clear() {
    size_ = 0;
    count_ = 0;
  }
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  std::size_t remaining() const { return kCapacity - size_; }
  std::size_t command_count() const { return count_; }
  // The datagram to send: the commands back to back, each ending in CR.
  std::span<const std::uint8_t> bytes() const;
  std::string_view view() const { return {buffer_.data(), size_}; }

 private:
  // Appends one whole command produced by `write` (into the free space), or nothing.
  template <typename Write>
  bool append(Write&& write);

  std::array<char, kCapacity> buffer_{};
  std::size_t size_ = 0;
  std::size_t count_ = 0;
};

}  // namespace quadtrack::ardrone
