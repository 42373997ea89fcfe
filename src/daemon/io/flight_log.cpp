#include "quadtrack/daemon/io/flight_log.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <string_view>

#include "quadtrack/common/thread_name.hpp"
#include "quadtrack/config/schema.hpp"
#include "quadtrack/control/flight_record.hpp"
#include "quadtrack/daemon/io/daemon_status.hpp"
#include "quadtrack/daemon/io/spsc_ring.hpp"

namespace quadtrack::daemon {

FlightLogSettings FlightLogSettings::from_config(const config::Config& config) {
  const config::SchemaReader r(config, kFlightLogSchema, "logging");
  FlightLogSettings s;
  s.flight_dir = r.text("flight_dir");
  s.max_flight_log_mb = r.number("max_flight_log_mb");
  s.ring_rows = r.integer("flight_log_ring_rows");
  return s;
}

const char* flight_log_header() {
  static const std::string header =
      std::string(control::flight_csv_header()) +
      ",flight_s,state,pose_age_ms,navdata_age_ms,latency_us,jitter_us,compute_us,battery_pct";
  return header.c_str();
}

std::size_t format_flight_log_row(const FlightLogRow& row, TimePoint flight_start, char* buffer,
                                  std::size_t size) {
  const std::size_t n = control::format_flight_csv_row(row.record, buffer, size);
  if (n == 0) return 0;
  char state[sizeof row.state + 1];
  const std::size_t state_len = ::strnlen(row.state, sizeof row.state);
  std::memcpy(state, row.state, state_len);
  state[state_len] = '\0';
  for (char* c = state; *c != '\0'; ++c)
    if (*c == ',' || *c == '\n' || *c == '"') *c = '_';  // keep the CSV one field
  const int m = std::snprintf(buffer + n, size - n, ",%.4f,%s,%.3f,%.3f,%.1f,%.1f,%.1f,%.1f",
                              seconds_since(flight_start, row.time), state, row.pose_age_ms,
                              row.navdata_age_ms, row.latency_us, row.jitter_us, row.compute_us,
                              row.battery_pct);
  if (m < 0 || static_cast<std::size_t>(m) >= size - n) return 0;
  return n + static_cast<std::size_t>(m);
}

namespace {

enum class Kind : std::uint8_t { kRow, kBegin, kEnd, kFlush };

struct Message {
  Kind kind = Kind::kRow;
  FlightLogRow row;
  TimePoint begin_time{};
  std::chrono::system_clock::time_point wall{};
  char name[64] = {};
};

struct PathText {
  char text[256];
};

constexpr std::size_t kControlReserve = 8;  // ring slots only begin/end/flush may use

// flight-YYYYMMDD-HHMMSS[-name].csv, with -2, -3, ... if taken.
std::string flight_file_name(const std::filesystem::path& dir,
                             std::chrono::system_clock::time_point wall, const char* name) {
  const std::time_t seconds = std::chrono::system_clock::to_time_t(wall);
  std::tm utc{};
  ::gmtime_r(&seconds, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &utc);
  std::string base = std::string("flight-") + stamp;
  if (name != nullptr && name[0] != '\0') {
    base += '-';
    for (const char* c = name; *c != '\0'; ++c) {
      const bool ok = (*c >= 'a' && *c <= 'z') || (*c >= 'A' && *c <= 'Z') ||
                      (*c >= '0' && *c <= '9') || *c == '_' || *c == '-' || *c == '.';
      base += ok ? *c : '_';
    }
  }
  std::string file = (dir / (base + ".csv")).string();
  for (int i = 2; std::filesystem::exists(file); ++i)
    file = (dir / (base + "-" + std::to_string(i) + ".csv")).string();
  return file;
}

}  // namespace

class FlightLog::Writer {
 public:
  Writer(const FlightLogSettings& settings)
      : dir_(settings.flight_dir),
        max_bytes_(static_cast<std::uint64_t>(settings.max_flight_log_mb * 1024.0 * 1024.0)),
        ring_(static_cast<std::size_t>(settings.ring_rows) + kControlReserve) {
    path_.store(PathText{});
    thread_ = std::thread([this] {
      name_this_thread("qt-flight-log");
      run();
    });
  }
  ~Writer() {
    stop_.store(true, std::memory_order_release);
    thread_.join();
    close();
  }

  // Producer side (flight thread).
  bool push_row(const FlightLogRow& row) noexcept {
    const bool ok = ring_.try_push_with(
        [&row](Message& m) {
          m.kind = Kind::kRow;
          m.row = row;
        },
        kControlReserve);
    if (ok) pushed_.fetch_add(1, std::memory_order_release);
    return ok;
  }
  bool push_control(Kind kind, TimePoint t, const char* name) noexcept {
    const auto wall = std::chrono::system_clock::now();
    const bool ok = ring_.try_push_with([&](Message& m) {
      m.kind = kind;
      m.begin_time = t;
      m.wall = wall;
      set_text(m.name, name != nullptr ? std::string_view(name) : std::string_view());
    });
    if (ok) pushed_.fetch_add(1, std::memory_order_release);
    return ok;
  }

  bool drained() const noexcept {
    return handled_.load(std::memory_order_acquire) == pushed_.load(std::memory_order_acquire);
  }

  std::atomic<std::uint64_t> rows_{0};
  std::atomic<std::uint64_t> capped_{0};
  std::atomic<std::uint64_t> open_failures_{0};
  LatestValue<PathText> path_;

 private:
  void run() {
    auto last_flush = std::chrono::steady_clock::now();
    for (;;) {
      const bool stopping = stop_.load(std::memory_order_acquire);
      bool any = false;
      while (Message* m = ring_.front()) {
        handle(*m);
        ring_.release();
        handled_.fetch_add(1, std::memory_order_release);
        any = true;
      }
      const auto now = std::chrono::steady_clock::now();
      if (file_ != nullptr && now - last_flush >= std::chrono::seconds(1)) {
        std::fflush(file_);  // a crash loses at most a second of rows
        last_flush = now;
      }
      if (stopping && ring_.front() == nullptr) return;
      if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

  void handle(const Message& m) {
    switch (m.kind) {
      case Kind::kBegin:
        close();
        open(m);
        break;
      case Kind::kEnd:
        close();
        break;
      case Kind::kFlush:
        if (file_ != nullptr) std::fflush(file_);
        break;
      case Kind::kRow:
        write_row(m.row);
        break;
    }
  }

  void open(const Message& m) {
    std::error_code error;
    std::filesystem::create_directories(dir_, error);
    const std::string file = flight_file_name(dir_, m.wall, m.name);
    file_ = std::fopen(file.c_str(), "w");
    if (file_ == nullptr) {
      open_failures_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
    start_ = m.begin_time;
    PathText text{};
    set_text(text.text, file);
    path_.store(text);
    const int n = std::fprintf(file_, "%s\n", flight_log_header());
    bytes_ = n > 0 ? static_cast<std::uint64_t>(n) : 0;
  }

  void write_row(const FlightLogRow& row) {
    if (file_ == nullptr) return;  // no flight open (or it could not be opened)
    char line[kFlightLogRowMax + 1];
    const std::size_t n = format_flight_log_row(row, start_, line, sizeof line - 1);
    if (n == 0 || bytes_ + n + 1 > max_bytes_) {
      capped_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    line[n] = '\n';
    std::fwrite(line, 1, n + 1, file_);
    bytes_ += n + 1;
    rows_.fetch_add(1, std::memory_order_relaxed);
  }

  void close() {
    if (file_ == nullptr) return;
    std::fclose(file_);  // flushes
    file_ = nullptr;
  }

  const std::filesystem::path dir_;
  const std::uint64_t max_bytes_;
  detail::SpscRing<Message> ring_;
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> pushed_{0};
  std::atomic<std::uint64_t> handled_{0};
  std::FILE* file_ = nullptr;
  TimePoint start_{};
  std::uint64_t bytes_ = 0;
  std::thread thread_;

 public:
  std::atomic<std::uint64_t> ring_full_{0};
};

FlightLog::FlightLog(const FlightLogSettings& settings) : enabled_(!settings.flight_dir.empty()) {
  if (enabled_) writer_ = std::make_unique<Writer>(settings);
}

FlightLog::~FlightLog() {
  if (writer_ != nullptr && in_flight_) end_flight();
  writer_.reset();  // drains the ring, then joins
}

bool FlightLog::prepare_dir(const FlightLogSettings& settings, std::string& error) {
  if (settings.flight_dir.empty()) return true;
  std::error_code ec;
  std::filesystem::create_directories(settings.flight_dir, ec);
  if (ec) {
    error = "logging.flight_dir: cannot create '" + settings.flight_dir + "': " + ec.message();
    return false;
  }
  const std::string probe = settings.flight_dir + "/.quadtrack-write-test";
  std::FILE* f = std::fopen(probe.c_str(), "w");
  if (f == nullptr) {
    error = "logging.flight_dir: cannot write in '" + settings.flight_dir +
            "': " + std::strerror(errno);
    return false;
  }
  std::fclose(f);
  std::filesystem::remove(probe, ec);
  return true;
}

bool FlightLog::begin_flight(TimePoint t, const char* name) noexcept {
  if (writer_ == nullptr) return false;
  if (!writer_->push_control(Kind::kBegin, t, name)) {
    writer_->ring_full_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  in_flight_ = true;
  return true;
}

bool FlightLog::push(const FlightLogRow& row) noexcept {
  if (writer_ == nullptr || !in_flight_) return false;
  if (writer_->push_row(row)) return true;
  writer_->ring_full_.fetch_add(1, std::memory_order_relaxed);
  return false;
}

void FlightLog::end_flight() noexcept {
  if (writer_ == nullptr || !in_flight_) return;
  // The reserve keeps room for this even when rows filled the ring.
  if (!writer_->push_control(Kind::kEnd, TimePoint{}, nullptr))
    writer_->ring_full_.fetch_add(1, std::memory_order_relaxed);
  in_flight_ = false;
}

void FlightLog::flush() noexcept {
  if (writer_ == nullptr) return;
  writer_->push_control(Kind::kFlush, TimePoint{}, nullptr);
}

std::uint64_t FlightLog::dropped() const noexcept {
  if (writer_ == nullptr) return 0;
  return writer_->ring_full_.load(std::memory_order_relaxed) +
         writer_->capped_.load(std::memory_order_relaxed);
}

std::uint64_t FlightLog::rows() const noexcept {
  return writer_ == nullptr ? 0 : writer_->rows_.load(std::memory_order_relaxed);
}

std::uint64_t FlightLog::open_failures() const noexcept {
  return writer_ == nullptr ? 0 : writer_->open_failures_.load(std::memory_order_relaxed);
}

const char* FlightLog::current_path() const noexcept {
  thread_local PathText copy{};
  copy = writer_ == nullptr ? PathText{} : writer_->path_.load();
  copy.text[sizeof copy.text - 1] = '\0';
  return copy.text;
}

bool FlightLog::drain(std::chrono::milliseconds timeout) const {
  if (writer_ == nullptr) return true;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!writer_->drained()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

}  // namespace quadtrack::daemon
