// Every tracker report in every capture of test/data/vrpn decodes to
// exactly (bit for bit) the values in its ground-truth CSVs.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>
#include <numbers>
#include <regex>

#include "capture_support.hpp"

using namespace quadtrack;
using namespace quadtrack::test;
using mocap::vrpn::Channel;

namespace {

struct CaptureCase {
  const char* pcap;
  const char* trajectory;
  const char* client_decoded;  // nullptr: none
  int pos_tcp, pos_udp;        // Pos_Quat reports per channel (docs/protocols/vrpn.md §10)
  int vel_acc_each;            // Velocity and Acceleration reports (each)
  int unsent_rows;             // trailing connected=1 rows that never reached the wire
};

std::string describe(const Report& r) {
  return r.kind + " " + std::to_string(r.tv_sec) + "." + std::to_string(r.tv_usec) + " sensor " +
         std::to_string(r.sensor) + " frame " + std::to_string(r.frame);
}

void check_bits(const std::string& what, double decoded, const std::string& csv_text) {
  INFO(what << ": decoded " << decoded << ", csv '" << csv_text << "'");
  CHECK(bits(decoded) == bits(number(csv_text)));
}

}  // namespace

TEST_CASE("every tracker report in every capture matches its CSVs bit for bit") {
  const CaptureCase c = GENERATE(
      CaptureCase{"a_full_session_udp.pcap", "a_trajectory.csv", nullptr, 1, 497, 0, 0},
      CaptureCase{"c_tcp_only_vel_acc.pcap", "c_trajectory.csv", "c_client_decoded.csv", 400, 0,
                  400, 0},
      CaptureCase{"d_udp_vel_acc.pcap", "d_trajectory.csv", "d_client_decoded.csv", 1, 400, 401, 0},
      CaptureCase{"g_udp_3sensors.pcap", "g_trajectory.csv", "g_client_decoded.csv", 3, 747, 0, 0},
      CaptureCase{"f_raw_tcp.pcap", "f_raw_tcp_trajectory.csv", nullptr, 202, 0, 0, 0},
      CaptureCase{"f_raw_tcp_udpdesc.pcap", "f_raw_tcp_udpdesc_trajectory.csv", nullptr, 202, 0, 0,
                  0},
      CaptureCase{"f_raw_tcp_ping.pcap", "f_raw_tcp_ping_trajectory.csv", nullptr, 202, 0, 0, 0},
      CaptureCase{"f_raw_lob.pcap", "f_raw_lob_trajectory.csv", nullptr, 1, 201, 0, 0},
      CaptureCase{"f_raw_lob_noudp.pcap", "f_raw_lob_noudp_trajectory.csv", nullptr, 202, 0, 0, 0},
      // The ICMP for the closed UDP port makes the server's next send fail: that
      // report is logged as connected but never reaches the wire (docs/protocols/vrpn.md §12).
      CaptureCase{"f_raw_lob_closeudp.pcap", "f_raw_lob_closeudp_trajectory.csv", nullptr, 1, 101,
                  0, 1});
  INFO("capture " << c.pcap);
  const CaptureResult result = decode_capture(c.pcap);
  REQUIRE(result.opened);
  CHECK(result.counters.decoder.rejected.total() == 0);
  CHECK(result.counters.decoder.udp_lost == 0);
  CHECK(result.counters.tcp_gaps == 0);

  std::map<Key, const Report*> decoded;
  int pos_tcp = 0, pos_udp = 0, vel = 0, acc = 0;
  for (const auto& r : result.reports) {
    CHECK(r.tracker == "drone1");
    const bool unique = decoded.emplace(Key{r.kind, r.tv_sec, r.tv_usec, r.sensor}, &r).second;
    INFO(describe(r));
    CHECK(unique);
    if (r.kind == "pos") ++(r.channel == Channel::kTcp ? pos_tcp : pos_udp);
    if (r.kind == "vel") ++vel;
    if (r.kind == "acc") ++acc;
  }
  CHECK(pos_tcp == c.pos_tcp);
  CHECK(pos_udp == c.pos_udp);
  CHECK(vel == c.vel_acc_each);
  CHECK(acc == c.vel_acc_each);

  // What the server sent: each connected row is one Pos_Quat (and one Velocity
  // whose vector is (vx, vy, vz) where the CSV has them).
  const Csv trajectory = read_csv(c.trajectory);
  const int col_k = trajectory.column("k"), col_connected = trajectory.column("connected");
  const int col_sec = trajectory.column("tv_sec"), col_usec = trajectory.column("tv_usec");
  const int col_sensor = trajectory.column("sensor"), col_x = trajectory.column("x");
  const int col_vx = trajectory.column("vx");
  REQUIRE(col_x > 0);
  REQUIRE(col_vx == col_x + 7);
  std::vector<long> unmatched_k;
  std::vector<long> connected_k;
  int matched_rows = 0;
  for (const auto& row : trajectory.rows) {
    REQUIRE(row.size() >= static_cast<std::size_t>(col_vx + 3));
    if (row[col_connected] != "1") continue;
    connected_k.push_back(std::stol(row[col_k]));
    const auto sec = static_cast<std::uint32_t>(std::stoul(row[col_sec]));
    const auto usec = static_cast<std::uint32_t>(std::stoul(row[col_usec]));
    const auto sensor = static_cast<std::int32_t>(std::stol(row[col_sensor]));
    const auto it = decoded.find(Key{"pos", sec, usec, sensor});
    if (it == decoded.end()) {
      unmatched_k.push_back(connected_k.back());
      continue;
    }
    ++matched_rows;
    const Report& r = *it->second;
    INFO(describe(r));
    for (int i = 0; i < 3; ++i) check_bits("pos", r.vec[i], row[col_x + i]);
    for (int i = 0; i < 4; ++i) check_bits("quat", r.quat[i], row[col_x + 3 + i]);
    if (!row[col_vx].empty()) {
      const auto v = decoded.find(Key{"vel", sec, usec, sensor});
      REQUIRE(v != decoded.end());
      for (int i = 0; i < 3; ++i) check_bits("vel", v->second->vec[i], row[col_vx + i]);
    }
  }
  // Every report came from a row, and every connected row but the unsent tail was decoded.
  CHECK(matched_rows == pos_tcp + pos_udp);
  REQUIRE(unmatched_k.size() == static_cast<std::size_t>(c.unsent_rows));
  for (std::size_t i = 0; i < unmatched_k.size(); ++i)
    CHECK(unmatched_k[i] == connected_k[connected_k.size() - unmatched_k.size() + i]);

  // What the reference client decoded: every field of every kind, dt included.
  if (c.client_decoded == nullptr) return;
  const Csv client = read_csv(c.client_decoded);
  REQUIRE(client.column("a0") == 4);
  std::size_t rows = 0;
  for (const auto& row : client.rows) {
    REQUIRE(row.size() >= 11);
    ++rows;
    const Key key{row[0], static_cast<std::uint32_t>(std::stoul(row[1])),
                  static_cast<std::uint32_t>(std::stoul(row[2])),
                  static_cast<std::int32_t>(std::stol(row[3]))};
    const auto it = decoded.find(key);
    INFO("client row " << rows << " " << row[0] << " " << row[1] << "." << row[2]);
    REQUIRE(it != decoded.end());
    const Report& r = *it->second;
    for (int i = 0; i < 3; ++i) check_bits("a", r.vec[i], row[4 + i]);
    for (int i = 0; i < 4; ++i) check_bits("q", r.quat[i], row[7 + i]);
    if (row[0] != "pos") {
      REQUIRE(row.size() == 12);
      check_bits("dt", r.dt, row[11]);
    }
  }
  CHECK(rows >= result.reports.size() - 3);  // the reference client missed at most a few
}
