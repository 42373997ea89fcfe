// quadtrack-inspect: decodes AR.Drone (AT commands, navdata) and VRPN traffic
// in a pcap and prints one line per message (--json: one JSON object per line).
#include <iostream>
#include <string>
#include <vector>

#include "quadtrack/inspect/dissector.hpp"

namespace {
constexpr const char* kUsage =
    "usage: quadtrack-inspect [--json] [--at-port N] [--navdata-port N] [--vrpn-port N] FILE.pcap\n"
    "       quadtrack-inspect [--json] --navdata FILE\n";

bool parse_port(const std::string& text, std::uint16_t& port) {
  try {
    const int value = std::stoi(text);
    if (value < 1 || value > 65535) return false;
    port = static_cast<std::uint16_t>(value);
    return true;
  } catch (...) {
    return false;
  }
}
}  // namespace

int main(int argc, char** argv) {
  using namespace quadtrack;
  inspect::Options options;
  std::string file;
  bool navdata_file = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--json") {
      options.json = true;
    } else if (arg == "--navdata") {
      navdata_file = true;
    } else if ((arg == "--at-port" || arg == "--navdata-port" || arg == "--vrpn-port") &&
               has_value) {
      std::uint16_t& port = arg == "--at-port"        ? options.at_port
                            : arg == "--navdata-port" ? options.navdata_port
                                                      : options.vrpn_port;
      if (!parse_port(argv[++i], port)) {
        std::cerr << "quadtrack-inspect: " << arg << ": not a port: " << argv[i] << "\n";
        return 64;
      }
    } else if (arg == "--help" || arg == "-h") {
      std::cout << kUsage;
      return 0;
    } else if (!arg.starts_with("--") && file.empty()) {
      file = arg;
    } else {
      std::cerr << "quadtrack-inspect: unexpected argument '" << arg << "'\n" << kUsage;
      return 64;
    }
  }
  if (file.empty()) {
    std::cerr << kUsage;
    return 64;
  }
  if (navdata_file) return inspect::inspect_navdata_file(file, options, std::cout);

  std::string error;
  auto reader = inspect::PcapReader::open(file, error);
  if (!reader) {
    std::cerr << "quadtrack-inspect: " << file << ": " << error << "\n";
    return 66;
  }
  std::vector<std::unique_ptr<inspect::Dissector>> dissectors;
  dissectors.push_back(inspect::make_ardrone_dissector(options));
  dissectors.push_back(inspect::make_vrpn_dissector(options));
  inspect::CapturedPacket packet;
  while (reader->next(packet)) {
    for (auto& dissector : dissectors) {
      if (dissector->feed(packet, std::cout)) break;
    }
  }
  for (auto& dissector : dissectors) dissector->finish(std::cout, std::cerr);
  return 0;
}
