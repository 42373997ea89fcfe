// Protocol dissectors of quadtrack-inspect. Each sees every packet of the
// capture in order and prints the ones that belong to its protocol.
#pragma once

#include <cstdint>
#include <memory>
#include <ostream>
#include <string>

#include "quadtrack/inspect/pcap_reader.hpp"

namespace quadtrack::inspect {

struct Options {
  bool json = false;
  std::uint16_t at_port = 5556;       // AR.Drone AT commands
  std::uint16_t navdata_port = 5554;  // AR.Drone navdata
  std::uint16_t vrpn_port = 3883;     // VRPN server
};

class Dissector {
 public:
  virtual ~Dissector() = default;
  // Returns true if the packet was this protocol's (printed or counted).
  virtual bool feed(const CapturedPacket& packet, std::ostream& out) = 0;
  // Called at the end of the capture: flushes what is pending to `out` and
  // prints counters (packets, rejected with their reasons) to `log`.
  virtual void finish(std::ostream& out, std::ostream& log) = 0;
};

std::unique_ptr<Dissector> make_ardrone_dissector(
    const Options& options);  // src/inspect/ardrone_dissector.cpp
std::unique_ptr<Dissector> make_vrpn_dissector(
    const Options& options);  // src/inspect/vrpn_dissector.cpp

// `--navdata FILE`: one raw navdata packet per file (src/inspect/ardrone_dissector.cpp).
int inspect_navdata_file(const std::string& path, const Options& options, std::ostream& out);

}  // namespace quadtrack::inspect
