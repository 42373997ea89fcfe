// Test helpers for the replay: the configuration the daemon tests fly (the
// 0.5 m square with autostart), a virtual daemon's capture of it, an
// in-process replay with its CSV, and a capture re-framed in another link layer.
#pragma once

#include <pcap/pcap.h>
#include <stdlib.h>

#include <array>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "quadtrack/config/config.hpp"
#include "quadtrack/inspect/pcap_reader.hpp"
#include "quadtrack/replay/flight_csv.hpp"
#include "quadtrack/replay/replayer.hpp"
#include "quadtrack/replay/virtual_flight.hpp"

namespace quadtrack::test {

inline config::Config square_config(const std::vector<std::string>& sets = {}) {
  auto c = config::Config::from_file(QUADTRACK_SOURCE_DIR "/config/sim.yaml");
  for (const char* s : {"sim.drone.takeoff_s=1.0", "mission.type=square",
                        "mission.square.side_m=0.5", "mission.square.speed_mps=0.25",
                        "mission.square.altitude_m=1.3", "daemon.autostart=true"}) {
    const std::string kv = s;
    c.set(kv.substr(0, kv.find('=')), kv.substr(kv.find('=') + 1));
  }
  for (const auto& kv : sets) c.set(kv.substr(0, kv.find('=')), kv.substr(kv.find('=') + 1));
  return c;
}

inline std::string temp_dir() {
  char templ[] = "/tmp/quadtrack-replay-test-XXXXXX";
  const char* dir = ::mkdtemp(templ);
  return dir != nullptr ? dir : "/tmp";
}

struct ReplayResult {
  bool opened = false;
  std::string read_error;
  replay::ReplayCounters counters;
  replay::CommandDiff diff;
  std::string csv;
  std::uint64_t moving_recorded = 0;  // compared ticks whose recorded PCMD moved (not hover)
};

inline ReplayResult replay_file(const config::Config& config, const std::string& path) {
  ReplayResult result;
  std::string error;
  auto reader = inspect::PcapReader::open(path, error);
  if (!reader) return result;
  result.opened = true;
  const auto settings = daemon::DaemonSettings::from_config(config);
  for (const char* section : daemon::kDaemonSections) config.reject_unknown({section});
  replay::Replayer replayer(settings, replay::CaptureEndpoints::from_settings(settings));
  char* buffer = nullptr;
  std::size_t size = 0;
  std::FILE* memory = ::open_memstream(&buffer, &size);
  replay::FlightCsv csv(memory);
  replayer.on_tick([&](const replay::ReplayTick& tick) {
    csv.add(tick);
    if (tick.compared && !tick.recorded.is_hover()) ++result.moving_recorded;
  });
  inspect::CapturedPacket packet;
  while (reader->next(packet)) replayer.feed(packet);
  replayer.finish();
  std::fclose(memory);
  result.csv.assign(buffer, size);
  std::free(buffer);
  result.read_error = reader->error();
  result.counters = replayer.counters();
  result.diff = replayer.diff();
  return result;
}

// Copies a Linux-cooked capture into `link_type` framing (as tcpdump on
// another interface would have written it): the same IP packets and
// timestamps (nanoseconds) behind another link header.
inline bool reframe(const std::string& in, const std::string& out, int link_type) {
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  pcap_t* src =
      pcap_open_offline_with_tstamp_precision(in.c_str(), PCAP_TSTAMP_PRECISION_NANO, errbuf);
  if (src == nullptr || pcap_datalink(src) != DLT_LINUX_SLL) return false;
  pcap_t* dead = pcap_open_dead_with_tstamp_precision(link_type, 65535, PCAP_TSTAMP_PRECISION_NANO);
  pcap_dumper_t* dumper = pcap_dump_open(dead, out.c_str());
  if (dumper == nullptr) return false;
  pcap_pkthdr* header = nullptr;
  const u_char* data = nullptr;
  std::vector<u_char> frame;
  while (pcap_next_ex(src, &header, &data) == 1) {
    if (header->caplen < 16) continue;
    const u_char* ip = data + 16;
    const std::size_t ip_len = header->caplen - 16;
    frame.clear();
    switch (link_type) {
      case DLT_EN10MB: {
        const u_char eth[14] = {2, 0, 0, 0, 0, 1, 2, 0, 0, 0, 0, 2, 0x08, 0x00};
        frame.insert(frame.end(), eth, eth + 14);
        break;
      }
      case DLT_LINUX_SLL2: {
        u_char sll2[20] = {0x08, 0x00, 0, 0, 0, 0, 0, 1, 0x03, 0x04, data[1], 6};
        frame.insert(frame.end(), sll2, sll2 + 20);
        break;
      }
      case DLT_NULL: {
        const std::uint32_t family = 2;  // AF_INET, host order
        const auto* p = reinterpret_cast<const u_char*>(&family);
        frame.insert(frame.end(), p, p + 4);
        break;
      }
      default:  // DLT_RAW: the IP packet alone
        break;
    }
    frame.insert(frame.end(), ip, ip + ip_len);
    pcap_pkthdr h = *header;
    h.caplen = static_cast<bpf_u_int32>(frame.size());
    h.len = static_cast<bpf_u_int32>(header->len - 16 + (frame.size() - ip_len));
    pcap_dump(reinterpret_cast<u_char*>(dumper), &h, frame.data());
  }
  pcap_dump_close(dumper);
  pcap_close(dead);
  pcap_close(src);
  return true;
}

// Copies a capture (any link type) with every progressive AT*PCMD / PCMD_MAG
// moved by `delta` on roll, pitch, gaz and yaw: as if the daemon that flew
// had computed other commands. The IP and UDP lengths follow the new text
// (UDP checksum 0: none). Returns the number of commands changed, -1 on error.
inline int shift_pcmds(const std::string& in, const std::string& out,
                       const std::array<float, 4>& delta) {
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  pcap_t* src =
      pcap_open_offline_with_tstamp_precision(in.c_str(), PCAP_TSTAMP_PRECISION_NANO, errbuf);
  if (src == nullptr || pcap_datalink(src) != DLT_LINUX_SLL) return -1;
  pcap_t* dead =
      pcap_open_dead_with_tstamp_precision(DLT_LINUX_SLL, 65535, PCAP_TSTAMP_PRECISION_NANO);
  pcap_dumper_t* dumper = pcap_dump_open(dead, out.c_str());
  if (dumper == nullptr) return -1;
  const auto shift = [&](const std::string& text, int& changed) {
    std::string result;
    std::size_t at = 0;
    while (true) {
      const auto start = text.find("AT*PCMD", at);
      if (start == std::string::npos) break;
      const auto end = text.find('\r', start);
      const auto eq = text.find('=', start);
      if (end == std::string::npos || eq == std::string::npos || eq > end) break;
      result += text.substr(at, eq + 1 - at);
      std::vector<std::string> fields;
      std::stringstream ss(text.substr(eq + 1, end - eq - 1));
      for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
      if (fields.size() >= 6 && (std::stol(fields[1]) & 1) != 0) {
        for (std::size_t i = 0; i < 4; ++i) {
          const auto bits = static_cast<std::int32_t>(std::stol(fields[2 + i]));
          float value;
          std::memcpy(&value, &bits, sizeof value);
          value += delta[i];
          std::int32_t moved;
          std::memcpy(&moved, &value, sizeof moved);
          fields[2 + i] = std::to_string(moved);
        }
        ++changed;
      }
      for (std::size_t i = 0; i < fields.size(); ++i) result += (i > 0 ? "," : "") + fields[i];
      at = end;
    }
    return result + text.substr(at);
  };
  int changed = 0;
  pcap_pkthdr* header = nullptr;
  const u_char* data = nullptr;
  while (pcap_next_ex(src, &header, &data) == 1) {
    std::vector<u_char> frame(data, data + header->caplen);
    constexpr std::size_t kIp = 16;  // the cooked header
    const std::size_t ihl = frame.size() > kIp ? (frame[kIp] & 0x0f) * 4u : 0;
    if (frame.size() > kIp + ihl + 8 && frame[kIp + 9] == 17) {
      const std::size_t udp = kIp + ihl;
      const std::string payload(frame.begin() + static_cast<long>(udp + 8), frame.end());
      const std::string moved = shift(payload, changed);
      if (moved != payload) {
        frame.resize(udp + 8);
        frame.insert(frame.end(), moved.begin(), moved.end());
        const std::size_t ip_total = frame.size() - kIp, udp_length = moved.size() + 8;
        frame[kIp + 2] = static_cast<u_char>(ip_total >> 8);
        frame[kIp + 3] = static_cast<u_char>(ip_total);
        frame[udp + 4] = static_cast<u_char>(udp_length >> 8);
        frame[udp + 5] = static_cast<u_char>(udp_length);
        frame[udp + 6] = frame[udp + 7] = 0;
        frame[kIp + 10] = frame[kIp + 11] = 0;  // the IPv4 header checksum, again
        std::uint32_t sum = 0;
        for (std::size_t i = 0; i < ihl; i += 2) sum += (frame[kIp + i] << 8) | frame[kIp + i + 1];
        while (sum >> 16) sum = (sum & 0xffff) + (sum >> 16);
        frame[kIp + 10] = static_cast<u_char>(~sum >> 8);
        frame[kIp + 11] = static_cast<u_char>(~sum);
      }
    }
    pcap_pkthdr h = *header;
    h.caplen = static_cast<bpf_u_int32>(frame.size());
    h.len = static_cast<bpf_u_int32>(frame.size());
    pcap_dump(reinterpret_cast<u_char*>(dumper), &h, frame.data());
  }
  pcap_dump_close(dumper);
  pcap_close(dead);
  pcap_close(src);
  return changed;
}

}  // namespace quadtrack::test
