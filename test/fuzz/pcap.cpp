// Fuzz target: the pcap reader (PcapReader::open_memory, the same code as a
// file) and quadtrack-inspect's dissectors (AR.Drone AT/navdata, VRPN with
// TCP reassembly and UDP matching), fed as quadtrack-inspect feeds them. The
// input is a whole capture file. Checks: frames are numbered in order, a
// packet's fields match its transport, the plain output is printable text
// (untrusted bytes escaped), every --json line is a JSON object, and the
// VRPN counters add up with the events reported.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_check.hpp"
#include "quadtrack/inspect/dissector.hpp"
#include "quadtrack/inspect/pcap_reader.hpp"
#include "quadtrack/inspect/vrpn_capture.hpp"

namespace {

using namespace quadtrack::inspect;

// Bounds one input's work: a capture of many tiny frames is cheap to write.
constexpr std::size_t kMaxPackets = 20000;

void check_packet(const PcapReader& reader, const CapturedPacket& packet, std::uint64_t& last) {
  FUZZ_CHECK(packet.frame > last && packet.frame == reader.frames());
  last = packet.frame;
  FUZZ_CHECK(packet.ts_nsec >= 0 && packet.ts_nsec < 1000000000);
  if (packet.transport == Transport::kUdp)
    FUZZ_CHECK(packet.tcp_flags == 0 && packet.tcp_sequence == 0);
  FUZZ_CHECK(packet.payload.size() <= 262144);  // libpcap's largest snapshot length
}

// Runs both dissectors over the capture as quadtrack-inspect does; returns what they printed.
std::string inspect(std::span<const std::uint8_t> bytes, bool json, std::string& log) {
  std::string error;
  auto reader = PcapReader::open_memory(bytes, error);
  if (!reader) {
    FUZZ_CHECK(!error.empty());
    return {};
  }
  Options options;
  options.json = json;
  std::vector<std::unique_ptr<Dissector>> dissectors;
  dissectors.push_back(make_ardrone_dissector(options));
  dissectors.push_back(make_vrpn_dissector(options));
  std::ostringstream out, err;
  CapturedPacket packet;
  std::uint64_t last = 0;
  for (std::size_t n = 0; n < kMaxPackets && reader->next(packet); ++n) {
    check_packet(*reader, packet, last);
    for (auto& dissector : dissectors)
      if (dissector->feed(packet, out)) break;
  }
  for (auto& dissector : dissectors) dissector->finish(out, err);
  log = err.str();
  return out.str();
}

void check_lines(const std::string& text, bool json) {
  std::string_view rest(text);
  FUZZ_CHECK(rest.empty() || rest.back() == '\n');
  while (!rest.empty()) {
    const auto end = rest.find('\n');
    const std::string_view line = rest.substr(0, end);
    rest.remove_prefix(end + 1);
    for (const char c : line) {
      const auto byte = static_cast<unsigned char>(c);
      FUZZ_CHECK(byte >= 0x20 && byte < 0x7f);
    }
    if (json) {
      const auto parsed = nlohmann::json::parse(line, nullptr, false);
      FUZZ_CHECK(!parsed.is_discarded() && parsed.is_object());
    }
  }
}

// VrpnCapture's counters against the events it reported.
void check_vrpn(std::span<const std::uint8_t> bytes) {
  std::string error;
  auto reader = PcapReader::open_memory(bytes, error);
  if (!reader) return;
  VrpnCapture capture;
  std::uint64_t messages = 0, rejected = 0, requests = 0, cookies = 0, packets = 0;
  const VrpnCapture::Handler handler = [&](const VrpnEvent& event) {
    FUZZ_CHECK(event.packet != nullptr);
    switch (event.kind) {
      case VrpnEvent::Kind::kMessage:
        FUZZ_CHECK(event.message != nullptr);
        ++messages;
        break;
      case VrpnEvent::Kind::kCookie:
        FUZZ_CHECK(event.cookie != nullptr);
        ++cookies;
        break;
      case VrpnEvent::Kind::kConnectionRequest:
        ++requests;
        break;
      case VrpnEvent::Kind::kRejected:
      case VrpnEvent::Kind::kStreamFailed:
        FUZZ_CHECK(event.error != quadtrack::mocap::vrpn::Error::kNone);
        ++rejected;
        break;
    }
  };
  CapturedPacket packet;
  for (std::size_t n = 0; n < kMaxPackets && reader->next(packet); ++n)
    if (capture.feed(packet, handler)) ++packets;
  capture.finish(handler);
  const VrpnCaptureCounters c = capture.counters();
  FUZZ_CHECK(c.packets == packets);
  FUZZ_CHECK(c.decoder.messages == messages);
  FUZZ_CHECK(c.connection_requests == requests);
  FUZZ_CHECK(c.links_forgotten <= c.links && cookies <= 2 * c.links);
  std::uint64_t kinds = 0;
  for (const auto k : c.decoder.by_kind) kinds += k;
  FUZZ_CHECK(kinds == c.decoder.messages &&
             c.decoder.tcp_messages + c.decoder.udp_messages == c.decoder.messages);
  FUZZ_CHECK(rejected <= c.decoder.rejected.total() + c.tcp_gaps + c.bad_connection_requests);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  std::string plain_log, json_log;
  const std::string plain = inspect(bytes, false, plain_log);
  check_lines(plain, false);
  check_lines(plain_log, false);
  const std::string json = inspect(bytes, true, json_log);
  check_lines(json, true);
  FUZZ_CHECK(plain_log == json_log);  // the counters do not depend on the output format
  check_vrpn(bytes);
  return 0;
}
