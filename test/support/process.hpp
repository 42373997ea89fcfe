// A child process for integration tests (quadtrack-sim serve, quadtrackd,
// quadtrackctl): spawned with arguments and extra environment, its stdout and
// stderr read line by line (a reader thread drains both pipes all the time, so
// a chatty child never blocks on a full pipe), signalled, waited for with a
// timeout, and killed (SIGKILL) and reaped on destruction.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace quadtrack::test {

// How a process ended.
struct ExitStatus {
  bool exited = false;  // true: normal exit with `code`; false: killed by `signal`
  int code = -1;
  int signal = 0;
  bool success() const { return exited && code == 0; }
};

class Process {
 public:
  // `program` is a path (no PATH search). `env` entries "NAME=value" are
  // added to (or replace in) this process's environment; "NAME" alone removes
  // it. Throws std::runtime_error when the program cannot be started.
  Process(std::string program, std::vector<std::string> args, std::vector<std::string> env = {});
  ~Process();  // SIGKILL if still running, then reaps
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }

  // The next complete line (without "\n") of stdout / stderr, waiting at most
  // `timeout`; nullopt on timeout or when the stream ended with nothing left.
  std::optional<std::string> read_line(std::chrono::milliseconds timeout);
  std::optional<std::string> read_stderr_line(std::chrono::milliseconds timeout);
  // Reads stdout (or stderr) lines until one satisfies `match`; returns it.
  std::optional<std::string> wait_for_line(const std::function<bool(const std::string&)>& match,
                                           std::chrono::milliseconds timeout, bool stderr = false);
  // Everything read from stdout / stderr so far (consumed lines included), for diagnostics.
  std::string stdout_text() const;
  std::string stderr_text() const;

  bool signal(int signal_number);  // false if the process was already reaped
  // Waits for the exit; nullopt if still running after `timeout`.
  std::optional<ExitStatus> wait(std::chrono::milliseconds timeout);
  bool running();

 private:
  struct Stream {
    int fd = -1;
    std::string partial;
    std::deque<std::string> lines;
    std::string all;
    bool closed = false;
  };
  void reader_loop();
  std::optional<std::string> next_line(Stream& stream, std::chrono::milliseconds timeout);
  bool reap(bool block);

  pid_t pid_ = -1;
  std::optional<ExitStatus> exit_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  Stream out_;
  Stream err_;
  int wake_fds_[2] = {-1, -1};  // tells the reader thread to stop
  std::thread reader_;
};

// Runs a program to completion (bounded by `timeout`, then SIGKILL) and
// returns its status and output; for short-lived tools like quadtrackctl.
struct RunResult {
  ExitStatus status;
  bool timed_out = false;
  std::string out;
  std::string err;
};
RunResult run_process(const std::string& program, const std::vector<std::string>& args,
                      std::chrono::milliseconds timeout, const std::vector<std::string>& env = {});

}  // namespace quadtrack::test
