// Test helpers: the tracker reports VrpnCapture finds in a pcap, and the
// ground-truth CSVs next to the captures (numbers parsed with strtod).
#pragma once

#include <bit>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "quadtrack/inspect/vrpn_capture.hpp"

namespace quadtrack::test {

inline const std::string kCaptureDir = QUADTRACK_DATA_DIR "/vrpn/";

// One Pos_Quat / Velocity / Acceleration as decoded: vec is pos, vel or acc.
struct Report {
  std::string kind;  // "pos", "vel", "acc" (the CSVs' names)
  mocap::vrpn::Channel channel = mocap::vrpn::Channel::kTcp;
  std::string tracker;
  std::uint32_t tv_sec = 0, tv_usec = 0;
  std::int32_t sensor = 0;
  std::array<double, 3> vec{};
  std::array<double, 4> quat{};
  double dt = 0;
  std::uint64_t frame = 0;
};

struct CaptureResult {
  std::vector<Report> reports;
  std::vector<inspect::VrpnEvent::Kind> events;
  std::vector<mocap::vrpn::MessageKind> kinds;  // every accepted message, in order
  inspect::VrpnCaptureCounters counters;
  bool opened = false;
};

inline CaptureResult decode_capture(const std::string& file, std::uint16_t port = 3883) {
  CaptureResult result;
  std::string error;
  auto reader = inspect::PcapReader::open(kCaptureDir + file, error);
  if (!reader) return result;
  result.opened = true;
  inspect::VrpnCapture capture(port);
  const auto handler = [&](const inspect::VrpnEvent& event) {
    result.events.push_back(event.kind);
    if (event.kind != inspect::VrpnEvent::Kind::kMessage) return;
    const auto& m = *event.message;
    result.kinds.push_back(m.kind);
    Report r;
    r.channel = event.channel;
    r.tracker = std::string(m.sender);
    r.tv_sec = m.header.time.sec;
    r.tv_usec = m.header.time.usec;
    r.frame = event.packet->frame;
    if (const auto* p = std::get_if<mocap::vrpn::PosQuat>(&m.body)) {
      r.kind = "pos", r.sensor = p->sensor, r.vec = p->pos, r.quat = p->quat;
    } else if (const auto* v = std::get_if<mocap::vrpn::Velocity>(&m.body)) {
      r.kind = "vel", r.sensor = v->sensor, r.vec = v->vel, r.quat = v->quat, r.dt = v->dt;
    } else if (const auto* a = std::get_if<mocap::vrpn::Acceleration>(&m.body)) {
      r.kind = "acc", r.sensor = a->sensor, r.vec = a->acc, r.quat = a->quat, r.dt = a->dt;
    } else {
      return;
    }
    result.reports.push_back(r);
  };
  inspect::CapturedPacket packet;
  while (reader->next(packet)) capture.feed(packet, handler);
  capture.finish(handler);
  result.counters = capture.counters();
  return result;
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int column(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

inline std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream stream(line);
  std::string field;
  while (std::getline(stream, field, ',')) fields.push_back(field);
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

inline Csv read_csv(const std::string& file) {
  Csv csv;
  std::ifstream in(kCaptureDir + file);
  std::string line;
  if (std::getline(in, line)) csv.header = split(line);
  while (std::getline(in, line))
    if (!line.empty()) csv.rows.push_back(split(line));
  return csv;
}

// The CSVs print doubles with 17 significant digits: strtod reads them back exactly.
inline double number(const std::string& text) { return std::strtod(text.c_str(), nullptr); }
inline std::uint64_t bits(double value) { return std::bit_cast<std::uint64_t>(value); }

using Key =
    std::tuple<std::string, std::uint32_t, std::uint32_t, std::int32_t>;  // kind, time, sensor

}  // namespace quadtrack::test
