#include "support/process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

extern char** environ;

namespace quadtrack::test {
namespace {

std::vector<std::string> merged_environment(const std::vector<std::string>& changes) {
  std::vector<std::string> env;
  for (char** e = environ; *e != nullptr; ++e) env.emplace_back(*e);
  for (const std::string& change : changes) {
    const auto eq = change.find('=');
    const std::string name = change.substr(0, eq);
    std::erase_if(env, [&](const std::string& entry) {
      return entry.compare(0, name.size(), name) == 0 && entry.size() > name.size() &&
             entry[name.size()] == '=';
    });
    if (eq != std::string::npos) env.push_back(change);
  }
  return env;
}

std::vector<char*> c_strings(std::vector<std::string>& strings) {
  std::vector<char*> out;
  for (auto& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

Process::Process(std::string program, std::vector<std::string> args, std::vector<std::string> env) {
  int out[2], err[2];
  if (::pipe2(out, O_CLOEXEC) != 0 || ::pipe2(err, O_CLOEXEC) != 0 ||
      ::pipe2(wake_fds_, O_CLOEXEC) != 0)
    throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err[1], STDERR_FILENO);

  std::vector<std::string> argv_strings;
  argv_strings.push_back(program);
  for (auto& a : args) argv_strings.push_back(std::move(a));
  std::vector<std::string> env_strings = merged_environment(env);
  auto argv = c_strings(argv_strings);
  auto envp = c_strings(env_strings);

  // The child starts with every signal at its default and none blocked,
  // however the test runner was started (nohup, a shell ignoring SIGPIPE):
  // the signal tests see what a program started from a terminal would.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t all, none;
  sigfillset(&all);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attributes, &all);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  const int rc =
      ::posix_spawn(&pid_, program.c_str(), &actions, &attributes, argv.data(), envp.data());
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  ::close(out[1]);
  ::close(err[1]);
  if (rc != 0) {
    ::close(out[0]);
    ::close(err[0]);
    close_fd(wake_fds_[0]);
    close_fd(wake_fds_[1]);
    pid_ = -1;
    throw std::runtime_error("cannot start " + program + ": " + std::strerror(rc));
  }
  out_.fd = out[0];
  err_.fd = err[0];
  reader_ = std::thread([this] { reader_loop(); });
}

Process::~Process() {
  if (pid_ > 0 && !exit_) {
    ::kill(pid_, SIGKILL);
    reap(true);
  }
  if (wake_fds_[1] >= 0) {
    const char byte = 1;
    [[maybe_unused]] const auto n = ::write(wake_fds_[1], &byte, 1);
  }
  if (reader_.joinable()) reader_.join();
  close_fd(out_.fd);
  close_fd(err_.fd);
  close_fd(wake_fds_[0]);
  close_fd(wake_fds_[1]);
}

void Process::reader_loop() {
  char buffer[4096];
  for (;;) {
    pollfd fds[3] = {{wake_fds_[0], POLLIN, 0}, {-1, POLLIN, 0}, {-1, POLLIN, 0}};
    {
      std::lock_guard lock(mutex_);
      if (!out_.closed) fds[1].fd = out_.fd;
      if (!err_.closed) fds[2].fd = err_.fd;
      if (out_.closed && err_.closed) return;
    }
    if (::poll(fds, 3, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    if (fds[0].revents != 0) return;
    for (int i = 1; i < 3; ++i) {
      if (fds[i].fd < 0 || fds[i].revents == 0) continue;
      const ssize_t n = ::read(fds[i].fd, buffer, sizeof buffer);
      std::lock_guard lock(mutex_);
      Stream& s = i == 1 ? out_ : err_;
      if (n <= 0) {
        if (n < 0 && errno == EINTR) continue;
        if (!s.partial.empty()) s.lines.push_back(std::move(s.partial));
        s.partial.clear();
        s.closed = true;
      } else {
        s.all.append(buffer, static_cast<std::size_t>(n));
        for (ssize_t k = 0; k < n; ++k) {
          if (buffer[k] == '\n') {
            s.lines.push_back(std::move(s.partial));
            s.partial.clear();
          } else {
            s.partial += buffer[k];
          }
        }
      }
      changed_.notify_all();
    }
  }
}

std::optional<std::string> Process::next_line(Stream& stream, std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return !stream.lines.empty() || stream.closed; });
  if (stream.lines.empty()) return std::nullopt;
  std::string line = std::move(stream.lines.front());
  stream.lines.pop_front();
  return line;
}

std::optional<std::string> Process::read_line(std::chrono::milliseconds timeout) {
  return next_line(out_, timeout);
}

std::optional<std::string> Process::read_stderr_line(std::chrono::milliseconds timeout) {
  return next_line(err_, timeout);
}

std::optional<std::string> Process::wait_for_line(
    const std::function<bool(const std::string&)>& match, std::chrono::milliseconds timeout,
    bool from_stderr) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) return std::nullopt;
    auto line = next_line(from_stderr ? err_ : out_, left);
    if (!line) {
      std::lock_guard lock(mutex_);
      if ((from_stderr ? err_ : out_).closed) return std::nullopt;
      continue;
    }
    if (match(*line)) return line;
  }
}

std::string Process::stdout_text() const {
  std::lock_guard lock(mutex_);
  return out_.all;
}

std::string Process::stderr_text() const {
  std::lock_guard lock(mutex_);
  return err_.all;
}

bool Process::signal(int signal_number) {
  if (pid_ <= 0 || exit_) return false;
  return ::kill(pid_, signal_number) == 0;
}

bool Process::reap(bool block) {
  if (exit_) return true;
  if (pid_ <= 0) return false;
  int status = 0;
  pid_t r;
  do {
    r = ::waitpid(pid_, &status, block ? 0 : WNOHANG);
  } while (r < 0 && errno == EINTR);
  if (r != pid_) return false;
  ExitStatus e;
  if (WIFEXITED(status)) {
    e.exited = true;
    e.code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    e.signal = WTERMSIG(status);
  }
  exit_ = e;
  return true;
}

std::optional<ExitStatus> Process::wait(std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!reap(false)) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  // The exit can come before the reader thread has drained the pipes: wait until
  // both reached their end, so that stdout_text() and stderr_text() hold the last
  // lines (bounded: a child the process left behind may hold a pipe open).
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, std::chrono::seconds(2), [&] { return out_.closed && err_.closed; });
  return exit_;
}

bool Process::running() { return pid_ > 0 && !reap(false); }

RunResult run_process(const std::string& program, const std::vector<std::string>& args,
                      std::chrono::milliseconds timeout, const std::vector<std::string>& env) {
  RunResult result;
  Process process(program, args, env);
  auto status = process.wait(timeout);
  if (!status) {
    result.timed_out = true;
    process.signal(SIGKILL);
    status = process.wait(std::chrono::seconds(10));
  }
  if (status) result.status = *status;
  // The pipes reach end of file once the child is gone; wait (bounded) for the last bytes.
  process.wait_for_line([](const std::string&) { return false; }, std::chrono::seconds(2));
  process.wait_for_line([](const std::string&) { return false; }, std::chrono::seconds(2), true);
  result.out = process.stdout_text();
  result.err = process.stderr_text();
  return result;
}

}  // namespace quadtrack::test
