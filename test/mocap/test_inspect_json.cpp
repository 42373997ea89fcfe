// quadtrack-inspect's VRPN output: --json lines read back bit for bit to the
// captures' CSVs, in-process and (if built) through the binary.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <sstream>

#include "capture_support.hpp"
#include "quadtrack/inspect/dissector.hpp"

using namespace quadtrack;
using namespace quadtrack::test;

namespace {

struct JsonReport {
  std::string type, tracker, vector_key;
  std::uint32_t tv_sec = 0, tv_usec = 0;
  std::int32_t sensor = 0;
  std::vector<double> vec, quat;
  std::optional<double> dt;
};

std::vector<double> numbers(const std::string& list) {
  std::vector<double> values;
  std::stringstream stream(list);
  std::string field;
  while (std::getline(stream, field, ',')) values.push_back(std::strtod(field.c_str(), nullptr));
  return values;
}

std::vector<JsonReport> parse_lines(const std::string& text) {
  const std::regex pattern(
      R"re(^\{"type":"(\w+)","tracker":"([^"]*)","tv_sec":(\d+),"tv_usec":(\d+),"sensor":(-?\d+),.*"(pos|vel|acc)":\[([^\]]*)\],"quat":\[([^\]]*)\](,"dt":([^,}]+))?\}$)re");
  std::vector<JsonReport> reports;
  std::stringstream stream(text);
  std::string line;
  while (std::getline(stream, line)) {
    std::smatch m;
    INFO("line: " << line);
    REQUIRE(std::regex_match(line, m, pattern));
    JsonReport r;
    r.type = m[1];
    r.tracker = m[2];
    r.vector_key = m[6];
    r.tv_sec = static_cast<std::uint32_t>(std::stoul(m[3]));
    r.tv_usec = static_cast<std::uint32_t>(std::stoul(m[4]));
    r.sensor = std::stoi(m[5]);
    r.vec = numbers(m[7]);
    r.quat = numbers(m[8]);
    if (m[10].matched) r.dt = std::strtod(std::string(m[10]).c_str(), nullptr);
    reports.push_back(r);
  }
  return reports;
}

std::string run_dissector(const std::string& file, bool json, std::string* log = nullptr) {
  inspect::Options options;
  options.json = json;
  auto dissector = inspect::make_vrpn_dissector(options);
  std::string error;
  auto reader = inspect::PcapReader::open(kCaptureDir + file, error);
  REQUIRE(reader);
  std::ostringstream out, err;
  inspect::CapturedPacket packet;
  while (reader->next(packet)) dissector->feed(packet, out);
  dissector->finish(out, err);
  if (log) *log = err.str();
  return out.str();
}

// Every client_decoded row appears in the JSON with the same bits.
void check_against_client_csv(const std::vector<JsonReport>& reports, const std::string& csv_file) {
  const std::map<std::string, std::string> kinds{
      {"pos_quat", "pos"}, {"velocity", "vel"}, {"acceleration", "acc"}};
  std::map<Key, const JsonReport*> by_key;
  for (const auto& r : reports) {
    CHECK(r.tracker == "drone1");
    CHECK(kinds.at(r.type) == r.vector_key);
    REQUIRE(r.vec.size() == 3);
    REQUIRE(r.quat.size() == 4);
    CHECK(r.dt.has_value() == (r.type != "pos_quat"));
    by_key[Key{r.vector_key, r.tv_sec, r.tv_usec, r.sensor}] = &r;
  }
  const Csv csv = read_csv(csv_file);
  REQUIRE(csv.rows.size() > 300);
  for (const auto& row : csv.rows) {
    const Key key{row[0], static_cast<std::uint32_t>(std::stoul(row[1])),
                  static_cast<std::uint32_t>(std::stoul(row[2])),
                  static_cast<std::int32_t>(std::stol(row[3]))};
    const auto it = by_key.find(key);
    REQUIRE(it != by_key.end());
    for (int i = 0; i < 3; ++i) CHECK(bits(it->second->vec[i]) == bits(number(row[4 + i])));
    for (int i = 0; i < 4; ++i) CHECK(bits(it->second->quat[i]) == bits(number(row[7 + i])));
    if (row[0] != "pos") CHECK(bits(*it->second->dt) == bits(number(row[11])));
  }
}

}  // namespace

TEST_CASE("inspect --json reads back bit for bit to the reference client's CSV") {
  for (const auto& [pcap, csv, lines] :
       {std::tuple{"d_udp_vel_acc.pcap", "d_client_decoded.csv", 1203},
        std::tuple{"c_tcp_only_vel_acc.pcap", "c_client_decoded.csv", 1200},
        std::tuple{"g_udp_3sensors.pcap", "g_client_decoded.csv", 750}}) {
    INFO(pcap);
    std::string log;
    const auto reports = parse_lines(run_dissector(pcap, true, &log));
    CHECK(reports.size() == static_cast<std::size_t>(lines));
    check_against_client_csv(reports, csv);
    CHECK(log.find(" 0 rejected") != std::string::npos);
  }
}

TEST_CASE("inspect plain mode prints one line per message including system messages") {
  std::string log;
  const std::string text = run_dissector("a_full_session_udp.pcap", false, &log);
  CHECK(text.find("connection request: call back '127.0.0.1' port 34921") != std::string::npos);
  CHECK(text.find("cookie 7.38 log_mode 0") != std::string::npos);
  CHECK(text.find("udp_description receives on '127.0.0.1' port 46564") != std::string::npos);
  CHECK(text.find("sender_description id 1 'drone1'") != std::string::npos);
  CHECK(text.find("type_description id 4 'vrpn_Tracker Pos_Quat'") != std::string::npos);
  CHECK(text.find("ping 'drone1'") != std::string::npos);
  CHECK(text.find("pong 'drone1'") != std::string::npos);
  // docs/protocols/vrpn.md E7, frame 25.
  CHECK(text.find("#25 ") != std::string::npos);
  CHECK(text.find("pos_quat 'drone1' sensor 0 pos [0.11000000000000001,0,1.5] quat "
                  "[0,0,0.068695854269097412,0.99763764945306621]") != std::string::npos);
  std::size_t lines = 0;
  for (const char c : text) lines += c == '\n';
  CHECK(lines == 1 + 2 + 560);  // request, 2 cookies, every message
  CHECK(log.find("vrpn: 560 messages (63 tcp, 497 udp)") != std::string::npos);
  CHECK(log.find("pos_quat 498") != std::string::npos);
  CHECK(log.find(" 0 rejected") != std::string::npos);
}

TEST_CASE("the quadtrack-inspect binary prints the same JSON") {
  const std::string binary = QUADTRACK_BINARY_DIR "/quadtrack-inspect";
  if (!std::filesystem::exists(binary)) {
    WARN("quadtrack-inspect not built; in-process check only");
    return;
  }
  const std::string command = binary + " --json " + kCaptureDir + "d_udp_vel_acc.pcap 2>/dev/null";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string output;
  char buffer[4096];
  while (const std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) output.append(buffer, n);
  CHECK(pclose(pipe) == 0);
  CHECK(output == run_dissector("d_udp_vel_acc.pcap", true));
}
