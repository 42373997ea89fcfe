// Reading a file that a config names: the config itself, an `extends` base, a
// mission or target CSV. One set of rules for all, so that no name (a FIFO,
// /dev/zero, a directory, a file of gigabytes) blocks, grows memory without
// bound or reads as an empty file.
#pragma once

#include <cstddef>
#include <string>

namespace quadtrack::config {

// Mission and target CSVs: 16 MiB, about 500,000 rows (80 min at 100 Hz).
inline constexpr std::size_t kMaxDataFileBytes = 16 * 1024 * 1024;

// The text of a regular file of at most `max_bytes`. Anything else is refused
// before a byte is read: the name is checked with stat() (a device is never
// opened), then opened non-blocking (a FIFO swapped in meanwhile does not wait
// for a writer) and checked again. On refusal: false, and `error` is
// "cannot read file 'PATH': WHY" (a name with a NUL byte is refused too: the
// system would read it cut short).
bool read_bounded_file(const std::string& path, std::size_t max_bytes, std::string& text,
                       std::string& error);

}  // namespace quadtrack::config
