// A fresh directory under /tmp for one test, removed with everything in it
// when the object goes.
#pragma once

#include <filesystem>
#include <string>

namespace quadtrack::test {

class TempDir {
 public:
  // `tag` names it (/tmp/quadtrack-<tag>-XXXXXX). Throws std::runtime_error
  // when no directory can be made.
  explicit TempDir(const std::string& tag);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace quadtrack::test
