// quadtrack-inspect's AR.Drone part: AT commands (UDP to options.at_port),
// navdata (UDP from options.navdata_port) and navdata triggers (UDP to it).
#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "quadtrack/ardrone/at_parser.hpp"
#include "quadtrack/ardrone/navdata.hpp"
#include "quadtrack/inspect/dissector.hpp"

namespace quadtrack::inspect {
namespace detail {
namespace {

using namespace quadtrack::ardrone;

// Shortest round-trip text (locale independent); JSON has no NaN, so null.
template <typename Number>
std::string number_text(Number value) {
  if constexpr (std::is_floating_point_v<Number>) {
    if (!std::isfinite(value)) return "null";
  }
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  return std::string(buffer, result.ptr);
}

std::string hex32(std::uint32_t value) {  // "0x4f800c10"
  static constexpr char kHex[] = "0123456789abcdef";
  std::string text = "0x";
  for (int shift = 28; shift >= 0; shift -= 4) text += kHex[(value >> shift) & 0xf];
  return text;
}

std::string json_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (u < 0x20 || u >= 0x7f) {  // control and non-ASCII bytes: the input is untrusted
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\u00";
      out += kHex[u >> 4];
      out += kHex[u & 0xf];
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// Appends `item` to a list, with `separator` between items.
void append_item(std::string& list, bool first, std::string_view separator, std::string_view item) {
  if (!first) list += separator;
  list += item;
}

// Builds one output line, as JSON ({"key":value,...}) or as text (key=value ...).
class Line {
 public:
  explicit Line(bool json) : json_(json) {}

  Line& raw(std::string_view key, const std::string& json_value, const std::string& text_value) {
    if (json_) {
      text_ += first_ ? "{" : ",";
      text_ += json_string(key) + ":" + json_value;
    } else {
      if (!first_) text_ += ' ';
      text_ += key.empty() ? text_value : std::string(key) + "=" + text_value;
    }
    first_ = false;
    return *this;
  }
  Line& str(std::string_view key, std::string_view value) {
    return raw(key, json_string(value), std::string(value));
  }
  Line& quoted(std::string_view key, std::string_view value) {  // quoted in text too
    return raw(key, json_string(value), json_string(value));
  }
  template <typename Number>
  Line& num(std::string_view key, Number value) {
    const std::string text = number_text(value);
    return raw(key, text, text);
  }
  Line& boolean(std::string_view key, bool value) {
    return raw(key, value ? "true" : "false", value ? "true" : "false");
  }
  Line& null(std::string_view key) { return raw(key, "null", "-"); }
  // A text-only word (no key), absent from JSON.
  Line& word(const std::string& text) {
    if (json_) return *this;
    return raw("", "", text);
  }
  std::string done() const { return json_ ? text_ + "}" : text_; }

 private:
  bool json_;
  bool first_ = true;
  std::string text_;
};

void packet_fields(Line& line, const CapturedPacket* packet, std::string_view protocol) {
  if (packet != nullptr) {
    line.num("frame", packet->frame)
        .num("time", packet->time_s())
        .str("src", packet->source.to_string())
        .str("dst", packet->destination.to_string());
  }
  line.str("protocol", protocol);
}

void at_fields(Line& line, const AtCommand& c) {
  line.str("command", c.name).num("sequence", c.sequence);
  std::string json_args = "[", text_args;
  for (std::size_t i = 0; i < c.arg_count; ++i) {
    const AtArgument& a = c.args[i];
    const std::string value = a.is_string ? json_string(a.text) : number_text(a.integer);
    append_item(json_args, i == 0, ",", value);
    append_item(text_args, i == 0, ",", value);
  }
  line.raw("args", json_args + "]", text_args);
  switch (c.type) {
    case AtCommandType::kRef: {
      const std::uint32_t ctrl = c.ref_ctrl();
      line.boolean("takeoff", (ctrl & ref_bits::kTakeoff) != 0)
          .boolean("emergency", (ctrl & ref_bits::kEmergency) != 0)
          .boolean("legacy_bits", (ctrl & ref_bits::kLegacyBase) == ref_bits::kLegacyBase);
      break;
    }
    case AtCommandType::kPcmd:
    case AtCommandType::kPcmdMag: {
      const PcmdMag m = c.pcmd_mag();
      line.num("flags", m.pcmd.flags)
          .boolean("hover", m.pcmd.is_hover())
          .num("roll", m.pcmd.roll)
          .num("pitch", m.pcmd.pitch)
          .num("gaz", m.pcmd.gaz)
          .num("yaw", m.pcmd.yaw);
      if (c.type == AtCommandType::kPcmdMag)
        line.num("psi", m.psi).num("psi_accuracy", m.psi_accuracy);
      break;
    }
    case AtCommandType::kCalib:
      line.num("device", c.calib_device());
      break;
    case AtCommandType::kConfig:
      line.quoted("key", c.config_key()).quoted("value", c.config_value());
      break;
    case AtCommandType::kConfigIds:
      line.quoted("session", c.config_session())
          .quoted("profile", c.config_profile())
          .quoted("application", c.config_application());
      break;
    case AtCommandType::kCtrl:
      line.num("mode", c.ctrl_mode()).num("argument", c.ctrl_argument());
      break;
    default:
      break;
  }
}

std::string navdata_line(const Navdata& n, NavdataError error, std::size_t size,
                         const CapturedPacket* packet, bool json) {
  Line line(json);
  packet_fields(line, packet, "navdata");
  line.num("size", size);
  if (error != NavdataError::kOk) line.str("error", to_string(error));
  if (error == NavdataError::kOversized || error == NavdataError::kBadMagic ||
      (error == NavdataError::kTruncated && size < kNavdataHeaderBytes)) {
    if (error == NavdataError::kBadMagic) line.raw("magic", number_text(n.magic), hex32(n.magic));
    line.boolean("checksum_ok", false);
    return line.done();
  }
  line.num("sequence", n.sequence).raw("state", number_text(n.state), hex32(n.state));
  std::string json_bits = "[", text_bits;
  for (const StateBitName& bit : state_bit_names()) {
    if ((n.state & bit.mask) == 0) continue;
    append_item(json_bits, json_bits.size() == 1, ",", json_string(bit.name));
    append_item(text_bits, text_bits.empty(), "|", bit.name);
  }
  line.raw("state_bits", json_bits + "]", text_bits.empty() ? "-" : text_bits);
  line.num("vision_flag", n.vision_flag);
  if (n.has_demo) {
    const NavdataDemo& d = n.demo;
    line.str("ctrl_state", ctrl_state_name(d.major()))
        .str("ctrl_minor", ctrl_minor_name(d.major(), d.minor()))
        .num("battery_pct", d.battery_pct)
        .num("altitude_m", d.altitude_m())
        .num("theta_rad", d.theta_rad())
        .num("phi_rad", d.phi_rad())
        .num("psi_rad", d.psi_rad())
        .num("vx_m_s", d.vx_m_s())
        .num("vy_m_s", d.vy_m_s())
        .num("vz_m_s", d.vz_m_s());
  } else {
    line.null("ctrl_state").null("battery_pct").null("altitude_m");
  }
  if (n.has_time) line.num("time_s", n.time_s());
  std::string json_tags = "[", text_tags;
  for (const std::uint16_t tag : n.tags()) {
    append_item(json_tags, json_tags.size() == 1, ",", number_text(tag));
    append_item(text_tags, text_tags.empty(), ",", number_text(tag));
  }
  line.raw("options", json_tags + "]", "[" + text_tags + "]");
  if (n.unknown_options > 0) line.num("unknown_options", n.unknown_options);
  line.boolean("checksum_ok", n.checksum_ok);
  return line.done();
}

class ArdroneDissector final : public Dissector {
 public:
  explicit ArdroneDissector(const Options& options) : options_(options) {}

  bool feed(const CapturedPacket& packet, std::ostream& out) override {
    if (packet.transport != Transport::kUdp) return false;
    const auto& payload = packet.payload;
    // A client bound to 5554 itself (ARDroneLib does) sends its trigger from
    // 5554 to 5554: triggers are the tiny datagrams (1 byte, int32 1, "Init").
    if (packet.destination.port == options_.navdata_port &&
        (payload.size() <= 4 || packet.source.port != options_.navdata_port)) {
      ++triggers_;
      Line line(options_.json);
      packet_fields(line, &packet, "navdata_trigger");
      out << line.num("size", payload.size()).done() << '\n';
      return true;
    }
    if (packet.source.port == options_.navdata_port) {
      Navdata navdata;
      const NavdataError error = decode_navdata(payload, navdata);
      navdata_counters_.count(error);
      out << navdata_line(navdata, error, payload.size(), &packet, options_.json) << '\n';
      return true;
    }
    if (packet.destination.port == options_.at_port) {
      ++at_counters_.datagrams;
      AtDatagramReader reader(payload);
      AtCommand command;
      for (AtParseStatus status; (status = reader.next(command)) != AtParseStatus::kEnd;) {
        at_counters_.count(status);
        Line line(options_.json);
        packet_fields(line, &packet, "at");
        if (status == AtParseStatus::kOk) {
          at_fields(line, command);
        } else {
          line.str("error", to_string(status));
          if (status == AtParseStatus::kDatagramTooLarge) {
            line.num("size", payload.size());
          } else {
            line.quoted("text", command.text);
          }
        }
        out << line.done() << '\n';
      }
      return true;
    }
    return false;
  }

  void finish(std::ostream&, std::ostream& log) override {
    if (at_counters_.datagrams == 0 && triggers_ == 0 && navdata_counters_.accepted == 0 &&
        navdata_counters_.rejected_total() == 0) {
      return;
    }
    log << "ardrone: " << at_counters_.datagrams << " AT datagrams, " << at_counters_.commands
        << " commands, " << at_counters_.rejected_total() << " rejected";
    for (std::size_t i = 0; i < kAtParseStatusCount; ++i) {
      if (at_counters_.rejected[i] > 0) {
        log << " (" << to_string(static_cast<AtParseStatus>(i)) << ": " << at_counters_.rejected[i]
            << ")";
      }
    }
    log << "; " << navdata_counters_.accepted + navdata_counters_.rejected_total()
        << " navdata packets, " << navdata_counters_.rejected_total() << " rejected";
    for (std::size_t i = 0; i < kNavdataErrorCount; ++i) {
      if (navdata_counters_.rejected[i] > 0) {
        log << " (" << to_string(static_cast<NavdataError>(i)) << ": "
            << navdata_counters_.rejected[i] << ")";
      }
    }
    log << "; " << triggers_ << " navdata triggers\n";
  }

 private:
  Options options_;
  AtCounters at_counters_;
  NavdataCounters navdata_counters_;
  std::uint64_t triggers_ = 0;
};

}  // namespace
}  // namespace detail

std::unique_ptr<Dissector> make_ardrone_dissector(const Options& options) {
  return std::make_unique<detail::ArdroneDissector>(options);
}

int inspect_navdata_file(const std::string& path, const Options& options, std::ostream& out) {
  std::ifstream file(path, std::ios::binary);
  if (!file) {
    std::cerr << "quadtrack-inspect: " << path << ": cannot open\n";
    return 66;  // EX_NOINPUT
  }
  // Read at most one byte more than a packet may have, so "oversized" is still seen.
  std::vector<std::uint8_t> bytes(ardrone::kMaxNavdataBytes + 1);
  file.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(file.gcount()));
  ardrone::Navdata navdata;
  const ardrone::NavdataError error = ardrone::decode_navdata(bytes, navdata);
  out << detail::navdata_line(navdata, error, bytes.size(), nullptr, options.json) << '\n';
  return error == ardrone::NavdataError::kOk ? 0 : 65;  // EX_DATAERR
}

}  // namespace quadtrack::inspect
