// The emergency stop cannot be locked out (issue 25): 1000 hostile
// connections to quadtrackd's control socket, each holding half a request,
// reopened as the daemon drops them, while the operator runs `quadtrackctl
// emergency` and `land` (separate processes, flying quadtrack-sim serve).
// Every one must get through; tools/lockout-bench measures how fast.
#include <signal.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <string>
#include <thread>
#include <vector>

#include "daemon/io/control_test_support.hpp"
#include "daemon_fixture.hpp"

using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

const std::string kCtl = QUADTRACK_BINARY_DIR "/quadtrackctl";

// Connections that each hold half a request; churn() closes and reopens them.
class Hostile {
 public:
  Hostile(std::string path, int count) : path_(std::move(path)), fds_(count, -1) {
    rlimit limit{};
    ::getrlimit(RLIMIT_NOFILE, &limit);
    if (limit.rlim_cur < 4096 && limit.rlim_max > limit.rlim_cur) {
      limit.rlim_cur = std::min<rlim_t>(limit.rlim_max, 4096);
      ::setrlimit(RLIMIT_NOFILE, &limit);
    }
    for (auto& fd : fds_) fd = open_one();
    // Counted before the churner starts: it owns fds_ from then on.
    for (const int fd : fds_) held_at_start_ += fd >= 0 ? 1 : 0;
    churner_ = std::thread([this] {
      // Bounded: stops when told, or after 10 minutes whatever happens.
      const auto give_up = std::chrono::steady_clock::now() + 10min;
      for (std::size_t i = 0; !stop_ && std::chrono::steady_clock::now() < give_up; ++i) {
        int& fd = fds_[i % fds_.size()];
        if (fd >= 0) ::close(fd);
        fd = open_one();
        if (fd >= 0) ++reopened_;
        if (i % 50 == 49) std::this_thread::sleep_for(1ms);
      }
    });
  }
  ~Hostile() {
    stop_ = true;
    churner_.join();
    for (const int fd : fds_)
      if (fd >= 0) ::close(fd);
  }
  std::size_t held_at_start() const { return held_at_start_; }
  std::uint64_t reopened() const { return reopened_; }

 private:
  int open_one() {
    const int fd = connect_nonblocking(path_);
    if (fd >= 0) (void)!::send(fd, "{\"cmd\":\"tak", 11, MSG_NOSIGNAL);  // no SIGPIPE here
    return fd;
  }
  std::string path_;
  std::vector<int> fds_;
  std::size_t held_at_start_ = 0;
  std::thread churner_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> reopened_{0};
};

}  // namespace

TEST_CASE(
    "quadtrackd: 1000 hostile connections held and churned - emergency and land get through") {
  World w;
  const std::string sock = w.dir + "/ctl.sock";
  Process daemon(kDaemon, w.daemon_args({}));
  REQUIRE(saw(daemon, "init -> landed", 30s));
  int emergencies = 0, lands = 0;
  std::uint64_t reopened = 0;
  std::size_t held = 0;
  {
    Hostile hostile(sock, 1000);
    held = hostile.held_at_start();
    std::this_thread::sleep_for(500ms);  // the churn is running
    for (int i = 0; i < 20; ++i) {
      const auto r = run_process(kCtl, {"--socket", sock, "emergency"}, 30s);
      INFO(r.out << r.err);
      if (r.status.success() && r.out.find("emergency: accepted") != std::string::npos)
        ++emergencies;
    }
    // land in emergency is the supervisor's to refuse or not: it must get a verdict (not 69).
    for (int i = 0; i < 5; ++i) {
      const auto r = run_process(kCtl, {"--socket", sock, "land"}, 30s);
      INFO(r.out << r.err);
      if (r.status.exited && (r.status.code == 0 || r.status.code == 1)) ++lands;
    }
    reopened = hostile.reopened();
  }
  WARN("lock-out attack: " << held << " connections held at first, " << reopened
                           << " reopened during the run; emergency " << emergencies
                           << "/20, land answered " << lands << "/5");
  CHECK(held >= 20);  // the attack filled the slots and the backlog
  CHECK(reopened > 1000);
  CHECK(emergencies == 20);
  CHECK(lands == 5);
  CHECK(saw(daemon, "-> emergency: operator_emergency", 5s));
  daemon.signal(SIGTERM);
  const auto exit = daemon.wait(10s);
  REQUIRE(exit.has_value());
  CHECK(exit->success());
  // The exit line counts what the attack cost: every urgent request served.
  const std::string err = daemon.stderr_text();
  const auto line = err.rfind("control socket: ");
  REQUIRE(line != std::string::npos);
  INFO(err.substr(line));
  CHECK(number_after(err.substr(line), "urgent_requests=") == 25);
  CHECK(number_after(err.substr(line), "urgent_refused=") == 0);
  CHECK(number_after(err.substr(line), "idle_closed=") +
            number_after(err.substr(line), "evicted=") +
            number_after(err.substr(line), "refused=") >
        100);
}
