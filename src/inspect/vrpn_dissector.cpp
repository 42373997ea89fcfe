// quadtrack-inspect's VRPN part: prints the messages VrpnCapture follows.
// --json: one line per tracker report, numbers with 17 significant digits
// (%.17g) so they read back bit for bit; plain: one line per event.
#include <cinttypes>
#include <cstdio>
#include <string>
#include <variant>

#include "quadtrack/inspect/dissector.hpp"
#include "quadtrack/inspect/vrpn_capture.hpp"

namespace quadtrack::inspect {
namespace {

namespace vrpn = mocap::vrpn;

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

template <std::size_t N>
std::string list(const std::array<double, N>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < N; ++i) {
    if (i != 0) text += ',';
    text += number(values[i]);
  }
  return text + "]";
}

std::string json_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (byte < 0x20 || byte >= 0x7f) {  // untrusted bytes: escape, never pass through
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", byte);
      out += escape;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// Names in plain lines: printable ASCII as is, anything else as \xNN.
std::string quoted(std::string_view text) {
  std::string out = "'";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (byte < 0x20 || byte >= 0x7f) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\x%02x", byte);
      out += escape;
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::string time_text(std::uint32_t sec, std::uint32_t usec) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%" PRIu32 ".%06" PRIu32, sec, usec);
  return buffer;
}

// Concatenation without `"literal" + std::string` (which trips g++ 12's -Wrestrict).
template <typename... Parts>
void append(std::string& out, const Parts&... parts) {
  (out.append(std::string_view(parts)), ...);
}

class VrpnDissector final : public Dissector {
 public:
  explicit VrpnDissector(const Options& options)
      : json_(options.json), capture_(options.vrpn_port) {}

  bool feed(const CapturedPacket& packet, std::ostream& out) override {
    return capture_.feed(packet, [&](const VrpnEvent& event) { print(event, out); });
  }

  void finish(std::ostream& out, std::ostream& log) override {
    capture_.finish([&](const VrpnEvent& event) { print(event, out); });
    const auto c = capture_.counters();
    const auto& d = c.decoder;
    log << "vrpn: " << c.packets << " packets, " << c.links << " links (" << c.links_forgotten
        << " forgotten), " << c.connection_requests << " connection requests ("
        << c.bad_connection_requests << " bad), " << c.tcp_segments << " tcp segments ("
        << c.tcp_duplicates << " duplicate, " << c.tcp_out_of_order << " out of order, "
        << c.tcp_gaps << " gaps), " << c.udp_datagrams << " udp datagrams\n";
    log << "vrpn: " << d.messages << " messages (" << d.tcp_messages << " tcp, " << d.udp_messages
        << " udp):";
    for (std::size_t k = 0; k < vrpn::kMessageKindCount; ++k)
      if (d.by_kind[k] != 0)
        log << " " << vrpn::to_string(static_cast<vrpn::MessageKind>(k)) << " " << d.by_kind[k];
    log << "; udp lost " << d.udp_lost << ", out of order " << d.udp_out_of_order
        << ", redescribed ids " << d.redescriptions << "\n";
    log << "vrpn: " << d.rejected.total() << " rejected";
    for (std::size_t e = 1; e < vrpn::kErrorCount; ++e)
      if (d.rejected.by_reason[e] != 0)
        log << " " << vrpn::to_string(static_cast<vrpn::Error>(e)) << " "
            << d.rejected.by_reason[e];
    log << "\n";
  }

 private:
  void print(const VrpnEvent& event, std::ostream& out) const {
    if (json_) {
      if (event.kind == VrpnEvent::Kind::kMessage) print_json(event, *event.message, out);
      return;
    }
    std::string line;
    append(line, "#", std::to_string(event.packet->frame), " ",
           time_text(static_cast<std::uint32_t>(event.packet->ts_sec),
                     static_cast<std::uint32_t>(event.packet->ts_nsec / 1000)),
           event.channel == vrpn::Channel::kUdp ? " VRPN/UDP " : " VRPN/TCP ",
           event.source.to_string(), "->", event.destination.to_string(), " ");
    const std::string link = std::to_string(event.link);
    switch (event.kind) {
      case VrpnEvent::Kind::kConnectionRequest:
        append(line, "connection request: call back ", quoted(event.request.host), " port ",
               std::to_string(event.request.port));
        break;
      case VrpnEvent::Kind::kCookie:
        append(line, "link ", link, " cookie ", std::to_string(event.cookie->major), ".",
               std::to_string(event.cookie->minor), " log_mode ",
               std::to_string(static_cast<int>(event.cookie->log_mode)),
               event.cookie->minor_mismatch ? " (other minor version)" : "");
        break;
      case VrpnEvent::Kind::kMessage:
        line += message_text(event);
        break;
      case VrpnEvent::Kind::kRejected:
        append(line, "link ", link, " rejected: ", vrpn::to_string(event.error));
        break;
      case VrpnEvent::Kind::kStreamFailed:
        append(line, "link ", link, " stream stops: ", vrpn::to_string(event.error));
        break;
    }
    out << line << "\n";
  }

  static std::string message_text(const VrpnEvent& event) {
    const auto& m = *event.message;
    std::string text;
    append(text, "link ", std::to_string(event.link), " seq ", std::to_string(m.header.seqno),
           " t ", time_text(m.header.time.sec, m.header.time.usec), " ", vrpn::to_string(m.kind));
    if (const auto* d = std::get_if<vrpn::NameDescription>(&m.body)) {
      append(text, " id ", std::to_string(d->id), " ", quoted(d->name));
    } else if (const auto* u = std::get_if<vrpn::UdpDescription>(&m.body)) {
      append(text, " receives on ", quoted(u->host), " port ", std::to_string(u->port));
    } else if (const auto* l = std::get_if<vrpn::LogDescription>(&m.body)) {
      append(text, " mode ", std::to_string(l->mode), " in ", quoted(l->in_file), " out ",
             quoted(l->out_file));
    } else if (const auto* p = std::get_if<vrpn::PosQuat>(&m.body)) {
      append(text, " ", quoted(m.sender), " sensor ", std::to_string(p->sensor), " pos ",
             list(p->pos), " quat ", list(p->quat));
    } else if (const auto* v = std::get_if<vrpn::Velocity>(&m.body)) {
      append(text, " ", quoted(m.sender), " sensor ", std::to_string(v->sensor), " vel ",
             list(v->vel), " quat ", list(v->quat), " dt ", number(v->dt));
    } else if (const auto* a = std::get_if<vrpn::Acceleration>(&m.body)) {
      append(text, " ", quoted(m.sender), " sensor ", std::to_string(a->sensor), " acc ",
             list(a->acc), " quat ", list(a->quat), " dt ", number(a->dt));
    } else if (m.kind != vrpn::MessageKind::kDisconnect) {
      append(text, " ", quoted(m.sender), " ", quoted(m.type), " ",
             std::to_string(m.payload.size()), " bytes");
    }
    return text;
  }

  static void print_json(const VrpnEvent& event, const vrpn::Decoded& m, std::ostream& out) {
    std::string fields;
    const auto head = [&](std::string_view type, std::int32_t sensor) {
      append(fields, "{\"type\":", json_string(type), ",\"tracker\":", json_string(m.sender),
             ",\"tv_sec\":", std::to_string(m.header.time.sec),
             ",\"tv_usec\":", std::to_string(m.header.time.usec),
             ",\"sensor\":", std::to_string(sensor),
             ",\"channel\":", event.channel == vrpn::Channel::kUdp ? "\"udp\"" : "\"tcp\"",
             ",\"frame\":", std::to_string(event.packet->frame),
             ",\"link\":", std::to_string(event.link));
    };
    if (const auto* p = std::get_if<vrpn::PosQuat>(&m.body)) {
      head("pos_quat", p->sensor);
      append(fields, ",\"pos\":", list(p->pos), ",\"quat\":", list(p->quat));
    } else if (const auto* v = std::get_if<vrpn::Velocity>(&m.body)) {
      head("velocity", v->sensor);
      append(fields, ",\"vel\":", list(v->vel), ",\"quat\":", list(v->quat),
             ",\"dt\":", number(v->dt));
    } else if (const auto* a = std::get_if<vrpn::Acceleration>(&m.body)) {
      head("acceleration", a->sensor);
      append(fields, ",\"acc\":", list(a->acc), ",\"quat\":", list(a->quat),
             ",\"dt\":", number(a->dt));
    } else {
      return;
    }
    out << fields << "}\n";
  }

  bool json_;
  VrpnCapture capture_;
};

}  // namespace

std::unique_ptr<Dissector> make_vrpn_dissector(const Options& options) {
  return std::make_unique<VrpnDissector>(options);
}

}  // namespace quadtrack::inspect
