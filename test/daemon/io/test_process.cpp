// The process helper that the integration tests use (support/process.hpp).
#include <signal.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <string>

#include "support/process.hpp"

using namespace quadtrack::test;
using namespace std::chrono_literals;

TEST_CASE("process: reads stdout and stderr lines and the exit code") {
  Process p("/bin/sh", {"-c", "echo one; echo two >&2; echo \"$QT_VALUE\"; exit 3"},
            {"QT_VALUE=from-env"});
  CHECK(p.read_line(10s) == std::optional<std::string>("one"));
  CHECK(p.read_line(10s) == std::optional<std::string>("from-env"));
  CHECK(p.read_stderr_line(10s) == std::optional<std::string>("two"));
  const auto status = p.wait(10s);
  REQUIRE(status.has_value());
  CHECK(status->exited);
  CHECK(status->code == 3);
  CHECK_FALSE(p.read_line(1s).has_value());  // end of stream
}

TEST_CASE("process: a removed variable is not inherited") {
  ::setenv("QT_PROCESS_TEST_VAR", "inherited", 1);
  const auto kept = run_process("/bin/sh", {"-c", "echo \"[$QT_PROCESS_TEST_VAR]\""}, 10s);
  CHECK(kept.out == "[inherited]\n");
  const auto removed = run_process("/bin/sh", {"-c", "echo \"[$QT_PROCESS_TEST_VAR]\""}, 10s,
                                   {"QT_PROCESS_TEST_VAR"});
  CHECK(removed.out == "[]\n");
  ::unsetenv("QT_PROCESS_TEST_VAR");
}

TEST_CASE("process: timeouts, signals and kill on destruction") {
  Process p("/bin/sh", {"-c", "echo ready; exec sleep 30"});
  CHECK(p.read_line(10s) == std::optional<std::string>("ready"));
  CHECK_FALSE(p.read_line(50ms).has_value());  // nothing more yet
  CHECK_FALSE(p.wait(50ms).has_value());       // still running
  CHECK(p.running());
  CHECK(p.signal(SIGTERM));
  const auto status = p.wait(10s);
  REQUIRE(status.has_value());
  CHECK_FALSE(status->exited);
  CHECK(status->signal == SIGTERM);
  CHECK_FALSE(p.signal(SIGTERM));  // already reaped

  pid_t pid = 0;
  {
    Process q("/bin/sh", {"-c", "exec sleep 30"});
    pid = q.pid();
    CHECK(::kill(pid, 0) == 0);
  }
  CHECK(::kill(pid, 0) != 0);  // killed and reaped
}

TEST_CASE("process: a chatty child does not block on a full pipe") {
  const auto r =
      run_process("/bin/sh",
                  {"-c",
                   "i=0; while [ $i -lt 3000 ]; do echo line-$i-xxxxxxxxxxxxxxxxxxxxxxxxxxxxxx "
                   ">&2; i=$((i+1)); done; echo done"},
                  60s);
  CHECK_FALSE(r.timed_out);
  CHECK(r.status.success());
  CHECK(r.out == "done\n");
  CHECK(r.err.size() > 65536);
}

TEST_CASE("process: a missing program is reported") {
  CHECK_THROWS(Process("/nonexistent/program", {}));
  const auto line_match = [](const std::string& l) { return l == "b"; };
  Process p("/bin/sh", {"-c", "echo a; echo b; echo c"});
  CHECK(p.wait_for_line(line_match, 10s) == std::optional<std::string>("b"));
  CHECK(p.read_line(10s) == std::optional<std::string>("c"));
}
