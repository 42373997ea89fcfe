// Fuzz target: the navdata decoder (decode_navdata). Checks that every packet
// gets exactly one answer (accepted or one reason, counted once), that what an
// accepted packet says is consistent (checksum, sizes, tags), and that an
// accepted packet re-encoded by NavdataWriter decodes to the same header,
// demo and time.
#include "quadtrack/ardrone/navdata.hpp"

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>

#include "fuzz_check.hpp"
#include "quadtrack/ardrone/navdata_encoder.hpp"

namespace {

using namespace quadtrack::ardrone;

bool same_bits(const NavdataDemo& a, const NavdataDemo& b) {
  // Bit for bit (a NaN angle must survive too); the struct is ten 4-byte fields.
  static_assert(sizeof(NavdataDemo) == 40);
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void check_round_trip(const Navdata& navdata) {
  NavdataWriter writer;
  writer.begin(navdata.state, navdata.sequence, navdata.vision_flag);
  if (navdata.has_demo) FUZZ_CHECK(writer.add_demo(navdata.demo));
  if (navdata.has_time) FUZZ_CHECK(writer.add_time(navdata.time_raw));
  const auto bytes = writer.finish();
  Navdata again;
  FUZZ_CHECK(decode_navdata(bytes, again) == NavdataError::kOk);
  FUZZ_CHECK(again.state == navdata.state && again.sequence == navdata.sequence &&
             again.vision_flag == navdata.vision_flag);
  FUZZ_CHECK(again.has_demo == navdata.has_demo && again.has_time == navdata.has_time);
  if (navdata.has_demo) FUZZ_CHECK(same_bits(again.demo, navdata.demo));
  if (navdata.has_time) FUZZ_CHECK(again.time_raw == navdata.time_raw);
  FUZZ_CHECK(again.checksum_ok && again.unknown_options == 0);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> packet(data, size);
  Navdata navdata;
  const NavdataError error = decode_navdata(packet, navdata);
  FUZZ_CHECK(static_cast<std::size_t>(error) < kNavdataErrorCount);
  FUZZ_CHECK(to_string(error) != "unknown");

  NavdataCounters counters;
  counters.count(error);
  FUZZ_CHECK(counters.accepted + counters.rejected_total() == 1);
  FUZZ_CHECK((counters.accepted == 1) == (error == NavdataError::kOk));

  FUZZ_CHECK(navdata.tags().size() <= kMaxRecordedOptions);
  FUZZ_CHECK(navdata.tags().size() <= navdata.option_count);
  FUZZ_CHECK(navdata.unknown_options <= navdata.option_count);
  // Every block walked has its 4-byte header inside the packet.
  FUZZ_CHECK(navdata.option_count * kOptionHeaderBytes <= size);

  if (error == NavdataError::kOk) {
    FUZZ_CHECK(size >= kBootstrapPacketBytes && size <= kMaxNavdataBytes);
    FUZZ_CHECK(navdata.magic == kNavdataMagic || navdata.magic == kNavdataMagicAlt);
    FUZZ_CHECK(navdata.has_checksum && navdata.checksum_ok);
    FUZZ_CHECK(navdata.checksum_stored == navdata.checksum_computed);
    FUZZ_CHECK(navdata.checksum_computed ==
               navdata_checksum(packet.first(size - kChecksumBlockBytes)));
    FUZZ_CHECK(!navdata.tags().empty());
    if (navdata.option_count <= kMaxRecordedOptions)
      FUZZ_CHECK(navdata.tags().back() == option_tag::kChecksum);
    check_round_trip(navdata);
  } else {
    FUZZ_CHECK(!(navdata.has_checksum && navdata.checksum_ok) ||
               error == NavdataError::kDataAfterChecksum || error == NavdataError::kBadDemoSize);
  }

  // The same bytes, the same answer.
  Navdata again;
  FUZZ_CHECK(decode_navdata(packet, again) == error);
  FUZZ_CHECK(again.option_count == navdata.option_count && again.sequence == navdata.sequence);
  return 0;
}
