// Scratch files and the errors of the config tests.
#pragma once

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "quadtrack/config/config.hpp"

namespace quadtrack::test {

// A scratch directory under the build directory, emptied first.
inline std::string config_scratch(const std::string& name) {
  const std::string dir = QUADTRACK_BINARY_DIR "/test-config/" + name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Writes `text` to `path`; returns the path.
inline std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// The message of the ConfigError `load` throws, checked to be one line that
// starts with the key it names; fails the test if `load` throws anything else
// or nothing.
template <typename Load>
std::string config_error_of(Load&& load) {
  try {
    load();
  } catch (const config::ConfigError& error) {
    const std::string what = error.what();
    CHECK(what.find('\n') == std::string::npos);
    CHECK(what.starts_with(config::detail::one_line(error.key()) + ": "));
    return what;
  }
  FAIL("no ConfigError");
  return "";
}

}  // namespace quadtrack::test
