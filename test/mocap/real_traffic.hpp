// Real bytes from the captures, for the stream and mutation tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "quadtrack/inspect/pcap_reader.hpp"

namespace quadtrack::test {

// The payload bytes one side sent on TCP (in capture order: the loopback
// captures have no retransmits), e.g. the server's stream from port 3883.
inline std::vector<std::uint8_t> tcp_stream_from(const std::string& path,
                                                 std::uint16_t source_port) {
  std::vector<std::uint8_t> stream;
  std::string error;
  auto reader = inspect::PcapReader::open(path, error);
  if (!reader) return stream;
  inspect::CapturedPacket packet;
  while (reader->next(packet))
    if (packet.transport == inspect::Transport::kTcp && packet.source.port == source_port)
      stream.insert(stream.end(), packet.payload.begin(), packet.payload.end());
  return stream;
}

// The UDP datagrams sent to `destination_port`.
inline std::vector<std::vector<std::uint8_t>> datagrams_to(const std::string& path,
                                                           std::uint16_t destination_port) {
  std::vector<std::vector<std::uint8_t>> datagrams;
  std::string error;
  auto reader = inspect::PcapReader::open(path, error);
  if (!reader) return datagrams;
  inspect::CapturedPacket packet;
  while (reader->next(packet))
    if (packet.transport == inspect::Transport::kUdp && packet.destination.port == destination_port)
      datagrams.emplace_back(packet.payload.begin(), packet.payload.end());
  return datagrams;
}

}  // namespace quadtrack::test
