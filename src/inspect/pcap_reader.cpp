#include "quadtrack/inspect/pcap_reader.hpp"

#include <pcap/pcap.h>

#include <cstdio>

namespace quadtrack::inspect {
namespace {

std::uint16_t be16(const std::uint8_t* p) { return static_cast<std::uint16_t>(p[0] << 8 | p[1]); }
std::uint32_t be32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} << 24 | std::uint32_t{p[1]} << 16 | std::uint32_t{p[2]} << 8 | p[3];
}

}  // namespace

std::string Endpoint::to_string() const {
  return std::to_string(ipv4 >> 24) + "." + std::to_string((ipv4 >> 16) & 0xff) + "." +
         std::to_string((ipv4 >> 8) & 0xff) + "." + std::to_string(ipv4 & 0xff) + ":" +
         std::to_string(port);
}

struct PcapReader::Handle {
  pcap_t* pcap = nullptr;
  ~Handle() {
    if (pcap != nullptr) pcap_close(pcap);
  }
};

std::unique_ptr<PcapReader> PcapReader::open(const std::string& path, std::string& error) {
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  // Nanosecond precision: libpcap scales a microsecond file up (exactly) and
  // hands a nanosecond file's stamps through untouched (the default would
  // round them to microseconds).
  pcap_t* pcap =
      pcap_open_offline_with_tstamp_precision(path.c_str(), PCAP_TSTAMP_PRECISION_NANO, errbuf);
  if (pcap == nullptr) {
    error = errbuf;
    return nullptr;
  }
  return adopt(pcap);
}

std::unique_ptr<PcapReader> PcapReader::open_memory(std::span<const std::uint8_t> bytes,
                                                    std::string& error) {
  // Read-only use of the buffer: fmemopen's "rb" never writes to it.
  std::FILE* file = bytes.empty()
                        ? nullptr
                        : ::fmemopen(const_cast<std::uint8_t*>(bytes.data()), bytes.size(), "rb");
  if (file == nullptr) {
    error = "empty capture";
    return nullptr;
  }
  char errbuf[PCAP_ERRBUF_SIZE] = {};
  pcap_t* pcap = pcap_fopen_offline_with_tstamp_precision(file, PCAP_TSTAMP_PRECISION_NANO, errbuf);
  if (pcap == nullptr) {
    std::fclose(file);  // pcap_close() closes it only once the capture is open
    error = errbuf;
    return nullptr;
  }
  return adopt(pcap);
}

std::unique_ptr<PcapReader> PcapReader::adopt(void* pcap) {
  std::unique_ptr<PcapReader> reader(new PcapReader());
  reader->handle_ = std::make_unique<Handle>();
  reader->handle_->pcap = static_cast<pcap_t*>(pcap);
  reader->link_type_ = pcap_datalink(reader->handle_->pcap);
  return reader;
}

PcapReader::~PcapReader() = default;

bool PcapReader::next(CapturedPacket& packet) {
  pcap_pkthdr* header = nullptr;
  const u_char* data = nullptr;
  for (;;) {
    const int status = pcap_next_ex(handle_->pcap, &header, &data);
    if (status == PCAP_ERROR) error_ = pcap_geterr(handle_->pcap);
    if (status != 1) return false;  // PCAP_ERROR_BREAK: the end of the file
    ++frame_;
    std::size_t length = header->caplen;
    std::size_t offset = 0;
    bool ipv4 = false;
    switch (link_type_) {
      case DLT_EN10MB:
        offset = 14;
        if (length >= 18 && be16(data + 12) == 0x8100) offset = 18;  // one 802.1Q tag
        ipv4 = length >= offset && be16(data + offset - 2) == 0x0800;
        break;
      case DLT_NULL:  // 4-byte address family in host order; 2 is AF_INET
      case DLT_LOOP:  // the same in network order
        offset = 4;
        ipv4 = length >= 4 && (data[0] == 2 || data[3] == 2);
        break;
      case DLT_LINUX_SLL:
        offset = 16;
        ipv4 = length >= 16 && be16(data + 14) == 0x0800;
        break;
      case DLT_LINUX_SLL2:  // protocol first, 20-byte header
        offset = 20;
        ipv4 = length >= 20 && be16(data) == 0x0800;
        break;
      case DLT_RAW:
#ifdef DLT_IPV4
      case DLT_IPV4:
#endif
        offset = 0;
        ipv4 = length >= 1 && (data[0] >> 4) == 4;
        break;
      default:
        break;
    }
    if (!ipv4 || length < offset + 20) {
      continue;
    }
    const std::uint8_t* ip = data + offset;
    const std::size_t ip_header = static_cast<std::size_t>(ip[0] & 0x0f) * 4;
    const std::size_t ip_total = be16(ip + 2);
    const std::uint8_t protocol = ip[9];
    const std::size_t available = length - offset;
    if (ip_header < 20 || ip_total < ip_header || ip_total > available ||
        (be16(ip + 6) & 0x3fff) != 0 /* fragments are not reassembled */) {
      continue;
    }
    const std::uint8_t* l4 = ip + ip_header;
    const std::size_t l4_length = ip_total - ip_header;
    packet.frame = frame_;
    // Nanoseconds at this precision. A file may hold a sub-second field of a
    // second or more, or a negative one: carried, so that 0 <= ts_nsec < 10^9.
    constexpr std::int64_t kNsPerS = 1000000000;
    const std::int64_t fraction = header->ts.tv_usec;
    packet.ts_sec = header->ts.tv_sec + fraction / kNsPerS;
    packet.ts_nsec = fraction % kNsPerS;
    if (packet.ts_nsec < 0) {
      packet.ts_nsec += kNsPerS;
      --packet.ts_sec;
    }
    packet.source.ipv4 = be32(ip + 12);
    packet.destination.ipv4 = be32(ip + 16);
    if (protocol == 17 && l4_length >= 8) {
      packet.transport = Transport::kUdp;
      packet.source.port = be16(l4);
      packet.destination.port = be16(l4 + 2);
      const std::size_t udp_length = be16(l4 + 4);
      const std::size_t payload_length =
          udp_length >= 8 && udp_length <= l4_length ? udp_length - 8 : l4_length - 8;
      packet.tcp_sequence = 0;
      packet.tcp_flags = 0;
      packet.payload = {l4 + 8, payload_length};
      return true;
    }
    if (protocol == 6 && l4_length >= 20) {
      const std::size_t tcp_header = static_cast<std::size_t>(l4[12] >> 4) * 4;
      if (tcp_header < 20 || tcp_header > l4_length) {
        continue;
      }
      packet.transport = Transport::kTcp;
      packet.source.port = be16(l4);
      packet.destination.port = be16(l4 + 2);
      packet.tcp_sequence = be32(l4 + 4);
      packet.tcp_flags = l4[13];
      packet.payload = {l4 + tcp_header, l4_length - tcp_header};
      return true;
    }
  }
}

}  // namespace quadtrack::inspect
