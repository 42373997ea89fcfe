#include "quadtrack/ardrone/at_encoder.hpp"

#include <charconv>
#include <cmath>

namespace quadtrack::ardrone {
namespace detail {

// Writes text into [pos, end); once anything does not fit (or is refused) the
// writer stays failed and the batch discards the whole command.
class TextWriter {
 public:
  TextWriter(char* begin, char* end) : begin_(begin), pos_(begin), end_(end) {}

  void raw(std::string_view text) {
    if (!ok_ || static_cast<std::size_t>(end_ - pos_) < text.size()) {
      ok_ = false;
      return;
    }
    for (const char c : text) *pos_++ = c;
  }
  template <typename Integer>
  void number(Integer value) {
    if (!ok_) return;
    const auto [ptr, ec] = std::to_chars(pos_, end_, value);  // locale independent
    if (ec != std::errc{}) {
      ok_ = false;
      return;
    }
    pos_ = ptr;
  }
  void argument(std::int32_t value) {
    raw(",");
    number(value);
  }
  void argument(float value) {
    if (!std::isfinite(value)) ok_ = false;
    argument(float_to_at_int(value));
  }
  void quoted(std::string_view text) {
    for (const char c : text) {
      if (c == '"' || c == '\r' || c == '\n' || c == '\0') ok_ = false;
    }
    raw(",\"");
    raw(text);
    raw("\"");
  }
  void start(std::string_view name, std::uint32_t seq) {
    raw("AT*");
    raw(name);
    raw("=");
    number(seq);
  }
  void end() { raw("\r"); }
  void fail() { ok_ = false; }

  bool ok() const { return ok_; }
  std::size_t written() const { return static_cast<std::size_t>(pos_ - begin_); }

 private:
  char* begin_;
  char* pos_;
  char* end_;
  bool ok_ = true;
};

bool is_config_id(std::string_view id) {
  if (id.size() != 8) return false;
  for (const char c : id) {
    const bool hex = (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f') || (c >= 'A' && c <= 'F');
    if (!hex) return false;
  }
  return true;
}

}  // namespace detail

ConfigValue ConfigValue::boolean(bool value) { return text(value ? "TRUE" : "FALSE"); }

ConfigValue ConfigValue::integer(std::int64_t value) {
  ConfigValue v;
  const auto [ptr, ec] = std::to_chars(v.data_.data(), v.data_.data() + kCapacity, value);
  v.valid_ = ec == std::errc{};
  v.size_ = v.valid_ ? static_cast<std::size_t>(ptr - v.data_.data()) : 0;
  return v;
}

ConfigValue ConfigValue::real(double value) {
  ConfigValue v;
  if (!std::isfinite(value)) return v;
  // Shortest round-trip text in fixed notation: the drone parses "0.2094", not "2.094e-01".
  const auto [ptr, ec] =
      std::to_chars(v.data_.data(), v.data_.data() + kCapacity, value, std::chars_format::fixed);
  v.valid_ = ec == std::errc{};
  v.size_ = v.valid_ ? static_cast<std::size_t>(ptr - v.data_.data()) : 0;
  return v;
}

ConfigValue ConfigValue::text(std::string_view value) {
  ConfigValue v;
  if (value.size() > kCapacity) return v;
  for (const char c : value) {
    if (c == '"' || c == '\r' || c == '\n' || c == '\0') return v;
  }
  for (std::size_t i = 0; i < value.size(); ++i) v.data_[i] = value[i];
  v.size_ = value.size();
  v.valid_ = true;
  return v;
}

template <typename Write>
bool AtBatch::append(Write&& write) {
  detail::TextWriter writer(buffer_.data() + size_, buffer_.data() + kCapacity);
  write(writer);
  writer.end();
  if (!writer.ok()) return false;
  size_ += writer.written();
  ++count_;
  return true;
}

bool AtBatch::ref(std::uint32_t seq, std::uint32_t ctrl) {
  return append([&](detail::TextWriter& w) {
    w.start("REF", seq);
    w.raw(",");
    w.number(ctrl);
  });
}

bool AtBatch::pcmd(std::uint32_t seq, const Pcmd& p) {
  return append([&](detail::TextWriter& w) {
    w.start("PCMD", seq);
    w.raw(",");
    w.number(p.flags);
    w.argument(p.roll);
    w.argument(p.pitch);
    w.argument(p.gaz);
    w.argument(p.yaw);
  });
}

bool AtBatch::pcmd_mag(std::uint32_t seq, const PcmdMag& p) {
  return append([&](detail::TextWriter& w) {
    w.start("PCMD_MAG", seq);
    w.raw(",");
    w.number(p.pcmd.flags);
    w.argument(p.pcmd.roll);
    w.argument(p.pcmd.pitch);
    w.argument(p.pcmd.gaz);
    w.argument(p.pcmd.yaw);
    w.argument(p.psi);
    w.argument(p.psi_accuracy);
  });
}

bool AtBatch::ftrim(std::uint32_t seq) {
  return append([&](detail::TextWriter& w) { w.start("FTRIM", seq); });
}

bool AtBatch::calib(std::uint32_t seq, std::int32_t device) {
  return append([&](detail::TextWriter& w) {
    w.start("CALIB", seq);
    w.argument(device);
  });
}

bool AtBatch::config(std::uint32_t seq, std::string_view key, std::string_view value) {
  return append([&](detail::TextWriter& w) {
    if (key.empty()) w.fail();
    w.start("CONFIG", seq);
    w.quoted(key);
    w.quoted(value);
  });
}

bool AtBatch::config(std::uint32_t seq, std::string_view key, const ConfigValue& value) {
  if (!value.valid()) return false;
  return config(seq, key, value.view());
}

bool AtBatch::config_ids(std::uint32_t seq, std::string_view session, std::string_view profile,
                         std::string_view application) {
  if (!detail::is_config_id(session) || !detail::is_config_id(profile) ||
      !detail::is_config_id(application)) {
    return false;
  }
  return append([&](detail::TextWriter& w) {
    w.start("CONFIG_IDS", seq);
    w.quoted(session);
    w.quoted(profile);
    w.quoted(application);
  });
}

bool AtBatch::comwdg(std::uint32_t seq) {
  return append([&](detail::TextWriter& w) { w.start("COMWDG", seq); });
}

bool AtBatch::ctrl(std::uint32_t seq, CtrlMode mode, std::int32_t argument) {
  return append([&](detail::TextWriter& w) {
    w.start("CTRL", seq);
    w.argument(static_cast<std::int32_t>(mode));
    w.argument(argument);
  });
}

std::span<const std::uint8_t> AtBatch::bytes() const {
  return {reinterpret_cast<const std::uint8_t*>(buffer_.data()), size_};
}

}  // namespace quadtrack::ardrone
