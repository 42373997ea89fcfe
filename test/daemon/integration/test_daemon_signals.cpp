// Signals in flight (issue 25): quadtrackd flying quadtrack-sim serve, both
// separate processes, gets every signal whose default action would end or
// stop it. The stop signals land, then exit 0; the others are logged and the
// flight goes on; a log pipe whose reader has gone does not end the daemon.
// common/process_signals.hpp holds the table; docs/architecture.md says why.
#include <signal.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.hpp"

using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

const std::string kCtl = QUADTRACK_BINARY_DIR "/quadtrackctl";

const std::vector<std::string> kHover = {"daemon.autostart=true", "mission.type=hover",
                                         "mission.duration_s=600",
                                         "mission.hover.position=[0, 0, 1.0]"};

std::string state_of(const std::string& sock) {
  const auto r = run_process(kCtl, {"--socket", sock, "status", "--json"}, 10s);
  const auto at = r.out.find("\"state\":\"");
  if (at == std::string::npos) return "unknown";
  const auto start = at + 9;
  return r.out.substr(start, r.out.find('"', start) - start);
}

// A stop signal in flight: the daemon says so, lands, and exits 0.
void lands_on(int number, const std::string& name) {
  INFO(name);
  World w;
  Process daemon(kDaemon, w.daemon_args(kHover));
  REQUIRE(saw(daemon, "-> flying", 30s));
  std::this_thread::sleep_for(500ms);
  REQUIRE(daemon.signal(number));
  const auto status = daemon.wait(40s);
  const std::string err = daemon.stderr_text();
  INFO(err);
  REQUIRE(status.has_value());
  CHECK(status->success());
  CHECK(err.find(name + ": landing before exit") != std::string::npos);
  CHECK(err.find("-> landing: shutdown") != std::string::npos);
  CHECK(err.find("landing -> landed: drone_landed") != std::string::npos);
}

}  // namespace

TEST_CASE("quadtrackd: signals with no meaning in flight are logged - the flight goes on") {
  World w;
  const std::string sock = w.dir + "/ctl.sock";
  Process daemon(kDaemon, w.daemon_args(kHover));
  REQUIRE(saw(daemon, "-> flying", 30s));
  struct Ignored {
    int number;
    std::string name;
  };
  const std::vector<Ignored> ignored = {
      {SIGUSR1, "SIGUSR1"},     {SIGUSR2, "SIGUSR2"}, {SIGALRM, "SIGALRM"},
      {SIGVTALRM, "SIGVTALRM"}, {SIGPROF, "SIGPROF"}, {SIGPOLL, "SIGPOLL"},
      {SIGPWR, "SIGPWR"},       {SIGXFSZ, "SIGXFSZ"}, {SIGTSTP, "SIGTSTP"},
      {SIGTTIN, "SIGTTIN"},     {SIGTTOU, "SIGTTOU"}, {SIGRTMIN + 2, "SIGRTMIN+2"},
  };
  for (const auto& s : ignored) {
    INFO(s.name);
    REQUIRE(daemon.signal(s.number));
    CHECK(saw(daemon, s.name + ": ignored (flying on)", 10s));
  }
  // SIGPIPE (here from kill) is ignored without a line: it must not end the process.
  REQUIRE(daemon.signal(SIGPIPE));
  std::this_thread::sleep_for(1s);
  CHECK(daemon.running());
  CHECK(state_of(sock) == "flying");
  CHECK(daemon.stderr_text().find("-> landing") == std::string::npos);

  // SIGHUP (the terminal closed) lands, then exits.
  REQUIRE(daemon.signal(SIGHUP));
  const auto status = daemon.wait(40s);
  const std::string err = daemon.stderr_text();
  INFO(err);
  REQUIRE(status.has_value());
  CHECK(status->success());
  CHECK(err.find("SIGHUP: landing before exit") != std::string::npos);
  CHECK(err.find("landing -> landed: drone_landed") != std::string::npos);
}

TEST_CASE("quadtrackd: SIGQUIT - SIGXCPU - SIGINT in flight land before exit 0") {
  // SIGTERM: daemon-integration: quadtrackd: SIGTERM in flight lands before it exits 0.
  lands_on(SIGQUIT, "SIGQUIT");
  lands_on(SIGXCPU, "SIGXCPU");
  lands_on(SIGINT, "SIGINT");
}

TEST_CASE("quadtrackd: a log pipe whose reader exits does not end the flight") {
  // `quadtrackd ... 2>&1 | head -1`: head exits after the first line, and
  // every later log line is written to a pipe nobody reads. The daemon must
  // fly its square (0.5 m at 0.5 m/s) to the end, land, and exit 0 (not 141,
  // killed by SIGPIPE).
  World w;
  std::vector<std::string> args = {
      "-c", "timeout -s KILL 80 \"$0\" \"$@\" 2>&1 | head -1; exit ${PIPESTATUS[0]}", kDaemon};
  for (const auto& a :
       w.daemon_args({"daemon.autostart=true", "daemon.exit_when_landed=true",
                      "mission.type=square", "mission.square.side_m=0.5",
                      "mission.square.speed_mps=0.5", "mission.square.altitude_m=1.0"}))
    args.push_back(a);
  const auto r = run_process("/bin/bash", args, 90s);
  INFO("stdout: " << r.out << "\nstderr: " << r.err);
  REQUIRE_FALSE(r.timed_out);
  CHECK(r.status.exited);
  CHECK(r.status.code == 0);
  // The flight went on after the pipe closed: the flight log has its rows.
  std::uintmax_t log_bytes = 0;
  for (const auto& e : std::filesystem::directory_iterator(w.dir))
    if (e.path().extension() == ".csv") log_bytes += e.file_size();
  CHECK(log_bytes > 10000);
}

TEST_CASE("quadtrack-sim serve: SIGUSR1 is logged and ignored - SIGHUP ends it as a stop") {
  SimServe serve(60);
  REQUIRE(serve.read_ports());
  REQUIRE(serve.process.signal(SIGUSR1));
  CHECK(saw(serve.process, "SIGUSR1: ignored", 10s));
  std::this_thread::sleep_for(200ms);
  CHECK(serve.process.running());
  REQUIRE(serve.process.signal(SIGHUP));
  const auto status = serve.process.wait(10s);
  REQUIRE(status.has_value());
  CHECK(status->success());
  CHECK(saw(serve.process, "SIGHUP: stopping", 1s));
  CHECK(serve.process.stdout_text().find("quadtrack-sim serve: counters") != std::string::npos);
}
