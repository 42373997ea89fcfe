// Capture e: the stock vrpn_server (vrpn_Tracker_Spin, e_vrpn.cfg) read by
// vrpn_print_devices. There is no CSV; the reference client's printout
// (e_client.log, 2 decimals) and the configured spin are the ground truth.
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <numbers>
#include <regex>

#include "capture_support.hpp"
#include "quadtrack/mocap/frames.hpp"

using namespace quadtrack;
using namespace quadtrack::test;

namespace {

struct Printed {
  std::string kind;  // pos, vel, acc
  std::vector<double> values;
};

// "     pos ( 0.00,  0.00,  0.00); quat ( 0.00,  0.00,  0.17,  0.98)"
std::vector<Printed> read_client_log() {
  std::vector<Printed> printed;
  std::ifstream in(kCaptureDir + "e_client.log");
  const std::regex line(
      R"(^\s+(pos|vel|acc) \(([^)]*)\); quat\w* \(([^)]*)\)(, dt\s+([-0-9.]+))?)");
  std::string text;
  while (std::getline(in, text)) {
    std::smatch m;
    if (!std::regex_search(text, m, line)) continue;
    Printed p{m[1], {}};
    for (const std::string& group : {std::string(m[2]), std::string(m[3])}) {
      std::stringstream fields(group);
      std::string field;
      while (std::getline(fields, field, ','))
        p.values.push_back(std::strtod(field.c_str(), nullptr));
    }
    if (m[5].matched) p.values.push_back(std::strtod(std::string(m[5]).c_str(), nullptr));
    printed.push_back(p);
  }
  return printed;
}

bool prints_as(const Report& r, const Printed& p) {
  std::vector<double> values(r.vec.begin(), r.vec.end());
  values.insert(values.end(), r.quat.begin(), r.quat.end());
  if (r.kind != "pos") values.push_back(r.dt);
  if (r.kind != p.kind || values.size() != p.values.size()) return false;
  for (std::size_t i = 0; i < values.size(); ++i) {
    char text[32];
    std::snprintf(text, sizeof text, "%.2f", values[i]);  // as vrpn_print_devices prints
    if (std::strtod(text, nullptr) != p.values[i]) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("the stock vrpn_server's spinning tracker decodes as its client printed it") {
  const CaptureResult result = decode_capture("e_stock_vrpn_server_spin.pcap");
  REQUIRE(result.opened);
  CHECK(result.counters.decoder.rejected.total() == 0);
  CHECK(result.counters.decoder.udp_lost == 0);
  CHECK(result.counters.connection_requests == 1);
  // The stock server registers one more sender than traj_server (docs/protocols/vrpn.md §7).
  CHECK(result.counters.decoder.kind(mocap::vrpn::MessageKind::kSenderDescription) == 6);

  std::vector<const Report*> pos;
  int vel = 0, acc = 0;
  for (const auto& r : result.reports) {
    CHECK(r.tracker == "drone1");
    // docs/protocols/vrpn.md §10: 0 on TCP, 275 on UDP.
    CHECK(r.channel == mocap::vrpn::Channel::kUdp);
    CHECK(r.sensor == 0);
    if (r.kind == "pos") pos.push_back(&r);
    vel += r.kind == "vel";
    acc += r.kind == "acc";
  }
  REQUIRE(pos.size() == 275);
  CHECK(vel == 275);
  CHECK(acc == 275);

  // Every report the client printed is there, in order.
  const auto printed = read_client_log();
  REQUIRE(printed.size() == 81);
  std::size_t next = 0;
  for (const auto& p : printed) {
    while (next < result.reports.size() && !prints_as(result.reports[next], p)) ++next;
    INFO("printed " << p.kind << " entry not found in order");
    REQUIRE(next < result.reports.size());
    ++next;
  }

  // vrpn_Tracker_Spin at 0.05 rev/s about z, at the origin.
  const double rate = 2 * std::numbers::pi * 0.05;
  double unwrapped = 0, previous = 0;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    const auto& r = *pos[i];
    CHECK(r.vec == std::array<double, 3>{0, 0, 0});
    CHECK((r.quat[0] == 0 && r.quat[1] == 0));
    CHECK(std::hypot(r.quat[2], r.quat[3]) == Approx(1).margin(1e-12));
    const double yaw = mocap::yaw_from_quaternion({r.quat[3], r.quat[0], r.quat[1], r.quat[2]});
    if (i > 0) unwrapped += std::remainder(yaw - previous, 2 * std::numbers::pi);
    previous = yaw;
  }
  const double seconds = (pos.back()->tv_sec - pos.front()->tv_sec) +
                         1e-6 * (static_cast<double>(pos.back()->tv_usec) - pos.front()->tv_usec);
  REQUIRE(seconds > 2.0);
  CHECK(unwrapped / seconds == Approx(rate).epsilon(0.01));
}
