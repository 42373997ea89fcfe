// The signals a long-running program of the tree (quadtrackd, quadtrack-sim
// serve) handles, and what each means. Every signal whose default action
// ends or stops the process is either a stop request or ignored and logged,
// never the kernel's default in flight (issue 25):
//
//   stop (land, then exit)  SIGTERM SIGINT SIGHUP SIGQUIT SIGXCPU
//   ignored, logged         SIGUSR1 SIGUSR2 SIGALRM SIGVTALRM SIGPROF SIGPOLL
//                           SIGPWR SIGSTKFLT SIGXFSZ SIGTSTP SIGTTIN SIGTTOU
//                           SIGRTMIN..SIGRTMAX
//   ignored, silent         SIGPIPE (a write to a closed pipe fails with EPIPE instead)
//
// SIGHUP stops because it means the terminal the program was started from
// is gone: its operator lost the log and Ctrl-C. Started under nohup
// (SIGHUP ignored on entry), it stays ignored. Synchronous faults (SIGSEGV,
// SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGTRAP, SIGSYS) keep their default: the
// process cannot be trusted after one. SIGKILL and SIGSTOP cannot be caught.
//
// Use: block_process_signals() first in main(), before any thread starts
// (threads inherit the mask, so no thread ever takes one with the default
// action), then wait_process_signal() in one thread. Header-only: the
// daemon and the simulator share it without sharing a library.
#pragma once

#include <signal.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace quadtrack {

enum class SignalAction : std::uint8_t { kStop, kIgnore };

struct ProcessSignal {
  int number = 0;
  SignalAction action = SignalAction::kIgnore;
  std::string name;  // "SIGHUP", "SIGRTMIN+3"
};

namespace detail {

struct NamedSignal {
  int number;
  const char* name;
  SignalAction action;
};

inline constexpr NamedSignal kNamedSignals[] = {
    {SIGTERM, "SIGTERM", SignalAction::kStop},       {SIGINT, "SIGINT", SignalAction::kStop},
    {SIGHUP, "SIGHUP", SignalAction::kStop},         {SIGQUIT, "SIGQUIT", SignalAction::kStop},
    {SIGXCPU, "SIGXCPU", SignalAction::kStop},       {SIGUSR1, "SIGUSR1", SignalAction::kIgnore},
    {SIGUSR2, "SIGUSR2", SignalAction::kIgnore},     {SIGALRM, "SIGALRM", SignalAction::kIgnore},
    {SIGVTALRM, "SIGVTALRM", SignalAction::kIgnore}, {SIGPROF, "SIGPROF", SignalAction::kIgnore},
    {SIGPOLL, "SIGPOLL", SignalAction::kIgnore},     {SIGPWR, "SIGPWR", SignalAction::kIgnore},
    {SIGSTKFLT, "SIGSTKFLT", SignalAction::kIgnore}, {SIGXFSZ, "SIGXFSZ", SignalAction::kIgnore},
    {SIGTSTP, "SIGTSTP", SignalAction::kIgnore},     {SIGTTIN, "SIGTTIN", SignalAction::kIgnore},
    {SIGTTOU, "SIGTTOU", SignalAction::kIgnore},
};

// SIGHUP was ignored when the process started (nohup): it stays ignored.
inline bool& hup_ignored_on_entry() {
  static bool ignored = false;
  return ignored;
}

}  // namespace detail

// What `number` means here (a signal outside the table: ignored).
inline ProcessSignal describe_signal(int number) {
  ProcessSignal s;
  s.number = number;
  for (const auto& named : detail::kNamedSignals) {
    if (named.number == number) {
      s.name = named.name;
      s.action = named.action;
    }
  }
  if (number == SIGHUP && detail::hup_ignored_on_entry()) s.action = SignalAction::kIgnore;
  if (s.name.empty()) {
    if (number >= SIGRTMIN && number <= SIGRTMAX) {
      s.name = "SIGRTMIN+" + std::to_string(number - SIGRTMIN);
    } else {
      s.name = "signal " + std::to_string(number);
    }
  }
  return s;
}

// Notes whether SIGHUP came ignored (nohup) and ignores SIGPIPE. Idempotent.
inline void prepare_process_signals() {
  struct sigaction hup {};
  if (::sigaction(SIGHUP, nullptr, &hup) == 0 && hup.sa_handler == SIG_IGN)
    detail::hup_ignored_on_entry() = true;
  struct sigaction ignore {};
  ignore.sa_handler = SIG_IGN;
  sigemptyset(&ignore.sa_mask);
  ::sigaction(SIGPIPE, &ignore, nullptr);
}

// Every handled signal's number (for an asio::signal_set).
inline std::vector<int> handled_signal_numbers() {
  std::vector<int> numbers;
  for (const auto& s : detail::kNamedSignals) numbers.push_back(s.number);
  for (int n = SIGRTMIN; n <= SIGRTMAX; ++n) numbers.push_back(n);
  return numbers;
}

inline sigset_t handled_signal_set() {
  sigset_t set;
  sigemptyset(&set);
  for (const int n : handled_signal_numbers()) sigaddset(&set, n);
  return set;
}

// prepare_process_signals(), then blocks every handled signal in the calling
// thread (and so in every thread it starts afterwards). Idempotent.
inline void block_process_signals() {
  prepare_process_signals();
  const sigset_t set = handled_signal_set();
  ::pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

// The next handled signal within `timeout` (they must be blocked:
// block_process_signals()); nullopt if none came.
inline std::optional<ProcessSignal> wait_process_signal(std::chrono::milliseconds timeout) {
  const sigset_t set = handled_signal_set();
  const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
  const timespec wait{static_cast<time_t>(ns / 1'000'000'000),
                      static_cast<long>(ns % 1'000'000'000)};
  const int number = ::sigtimedwait(&set, nullptr, &wait);
  if (number <= 0) return std::nullopt;  // EAGAIN (timeout) or EINTR
  return describe_signal(number);
}

}  // namespace quadtrack
