#include "quadtrack/config/bounded_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace quadtrack::config {

namespace {

// Why `info` is not a regular file, or nullptr if it is one.
const char* not_regular(const struct stat& info) {
  if (S_ISREG(info.st_mode)) return nullptr;
  if (S_ISDIR(info.st_mode)) return "is a directory";
  if (S_ISFIFO(info.st_mode)) return "not a regular file (a FIFO)";
  return "not a regular file";
}

}  // namespace

bool read_bounded_file(const std::string& path, std::size_t max_bytes, std::string& text,
                       std::string& error) {
  const auto fail = [&](const std::string& why) {
    error = "cannot read file '" + path + "': " + why;
    return false;
  };
  text.clear();
  if (path.find('\0') != std::string::npos) return fail("the name holds a NUL byte");
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) return fail(std::strerror(errno));
  if (const char* why = not_regular(info)) return fail(why);
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) return fail(std::strerror(errno));
  const auto close_and_fail = [&](const std::string& why) {
    ::close(fd);
    return fail(why);
  };
  if (::fstat(fd, &info) != 0) return close_and_fail(std::strerror(errno));
  if (const char* why = not_regular(info)) return close_and_fail(why);
  const std::string too_large = "larger than " + std::to_string(max_bytes) + " bytes";
  if (static_cast<std::size_t>(info.st_size) > max_bytes) return close_and_fail(too_large);
  // Read to the end (the file may have grown since fstat), one byte past the cap at most.
  char buffer[16384];
  while (text.size() <= max_bytes) {
    const ssize_t got = ::read(fd, buffer, sizeof buffer);
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return close_and_fail(std::strerror(errno));
    if (got == 0) break;
    text.append(buffer, static_cast<std::size_t>(got));
  }
  ::close(fd);
  if (text.size() > max_bytes) {
    text.clear();
    return fail(too_large);
  }
  return true;
}

}  // namespace quadtrack::config
