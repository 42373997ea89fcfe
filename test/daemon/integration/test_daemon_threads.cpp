// The threads docs/architecture.md lists, against the ones a running quadtrackd
// and quadtrack-sim serve have (their names in /proc/PID/task/*/comm): a thread
// added, removed or renamed without the table fails here.
#include <signal.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "daemon_fixture.hpp"
#include "support/sanitizer.hpp"

using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

// program -> the thread names the table lists for it.
std::multiset<std::string> documented(const std::string& program) {
  std::ifstream in(QUADTRACK_SOURCE_DIR "/docs/architecture.md");
  std::stringstream text;
  text << in.rdbuf();
  const std::string doc = text.str();
  const auto begin = doc.find("<!-- threads:begin -->");
  const auto end = doc.find("<!-- threads:end -->");
  REQUIRE(begin != std::string::npos);
  REQUIRE(end != std::string::npos);
  std::multiset<std::string> names;
  const std::regex row(R"(^\| `([^`]+)` \| `([^`]+)` \|)");
  std::istringstream lines(doc.substr(begin, end - begin));
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, row) && m[1] == program) names.insert(m[2]);
  }
  return names;
}

// The names of the threads of process `pid` now.
std::multiset<std::string> running(pid_t pid) {
  std::multiset<std::string> names;
  const std::string tasks = "/proc/" + std::to_string(pid) + "/task";
  for (const auto& task : std::filesystem::directory_iterator(tasks)) {
    std::ifstream comm(task.path() / "comm");
    std::string name;
    std::getline(comm, name);
    names.insert(name);
  }
  return names;
}

std::string joined(const std::multiset<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

TEST_CASE("quadtrackd: its threads are the ones docs/architecture.md lists - and serve's") {
  const auto daemon_doc = documented("quadtrackd");
  const auto serve_doc = documented("quadtrack-sim");
  REQUIRE(daemon_doc.size() >= 4);  // the table was found and read
  REQUIRE(serve_doc.size() == 1);
  World w;
  auto args = w.daemon_args({});
  args.insert(args.end(), {"--record", w.dir + "/threads.pcap"});
  Process daemon(kDaemon, args);
  REQUIRE(saw(daemon, "running: config", 20s));
  // Every thread starts before the "running" line; a moment for the scheduler.
  std::this_thread::sleep_for(200ms);
  auto daemon_now = running(daemon.pid());
  // ThreadSanitizer's runtime starts a background thread in every process,
  // named as the process: one more "quadtrackd" that is not the daemon's.
  if (kUnderTsan && daemon_now.count("quadtrackd") == 2)
    daemon_now.erase(daemon_now.find("quadtrackd"));
  const auto serve_now = running(w.serve.process.pid());
  daemon.signal(SIGTERM);
  const auto status = daemon.wait(20s);
  INFO("quadtrackd: " << joined(daemon_now) << " | documented: " << joined(daemon_doc));
  INFO("quadtrack-sim serve: " << joined(serve_now) << " | documented: " << joined(serve_doc));
  CHECK(daemon_now == daemon_doc);
  CHECK(serve_now == serve_doc);
  REQUIRE(status.has_value());
  CHECK(status->success());
}
