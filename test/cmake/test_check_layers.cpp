// The layer check (cmake/check_layers.cmake), which the build runs before any
// library: today's tree passes, and a copy of it with one seeded include that
// goes against the declared dependencies fails, naming the file and the layer;
// and docs/architecture.md's table of the layers is what CMakeLists.txt declares.
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "support/process.hpp"
#include "support/temp_dir.hpp"

namespace fs = std::filesystem;
using namespace quadtrack::test;
using namespace std::chrono_literals;

namespace {

RunResult check(const fs::path& root) {
  return run_process(QUADTRACK_CMAKE_COMMAND,
                     {"-DROOT=" + root.string(), "-DLAYERS=" QUADTRACK_LAYERS_FILE, "-P",
                      QUADTRACK_SOURCE_DIR "/cmake/check_layers.cmake"},
                     60s);
}

// A copy of the tree's include/ and src/ with `line` appended to `file`.
struct SeededTree {
  TempDir dir{"layers"};
  SeededTree(const std::string& file, const std::string& line) {
    for (const char* part : {"include", "src"}) {
      fs::copy(fs::path(QUADTRACK_SOURCE_DIR) / part, dir.path() / part,
               fs::copy_options::recursive);
    }
    const fs::path target = dir.path() / file;
    fs::create_directories(target.parent_path());
    std::ofstream(target, std::ios::app) << "\n" << line << "\n";
  }
};

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// The seeded include fails the check with exactly one problem, on `file`, naming `layer`.
void require_refused(const std::string& file, const std::string& line, const std::string& layer) {
  SeededTree tree(file, line);
  const auto result = check(tree.dir.path());
  INFO(result.err);
  REQUIRE_FALSE(result.timed_out);
  CHECK(result.status.exited);
  CHECK(result.status.code != 0);
  // CMake indents the message by two spaces and each problem line by two more.
  CHECK(count(result.err, "\n    ") == 1);  // one problem
  CHECK(result.err.find("\n    " + file + ": ") != std::string::npos);
  CHECK(result.err.find(layer) != std::string::npos);
}

}  // namespace

TEST_CASE("layer check: today's tree includes only what each library depends on") {
  const auto result = check(QUADTRACK_SOURCE_DIR);
  INFO(result.err);
  REQUIRE_FALSE(result.timed_out);
  CHECK(result.status.success());
  CHECK(result.out.find("include only what they depend on") != std::string::npos);
}

TEST_CASE(
    "layer check: an unchanged copy passes (the seeded cases differ from it only by the seed)") {
  SeededTree tree("src/control/tpc.cpp", "// no include");
  CHECK(check(tree.dir.path()).status.success());
}

TEST_CASE("layer check: control including the daemon fails - naming the file and the layer") {
  require_refused("src/control/tpc.cpp", "#include \"quadtrack/daemon/app/daemon.hpp\"",
                  "layer 'daemon/app'");
}

TEST_CASE("layer check: the daemon's core including the Asio VRPN client fails") {
  require_refused("include/quadtrack/daemon/flight_loop.hpp",
                  "#include \"quadtrack/mocap/client/vrpn_client.hpp\"", "layer 'mocap/client'");
}

TEST_CASE("layer check: a pure library including Asio fails") {
  require_refused("include/quadtrack/model/quadrotor_model.hpp", "#include <asio/io_context.hpp>",
                  "of 'asio'");
  require_refused("src/daemon/supervisor.cpp", "#  include <spdlog/spdlog.h>",
                  "of 'spdlog::spdlog'");
}

TEST_CASE("layer check: a sub-library including its parent (which depends on it) fails") {
  // control depends on control/follow; follow may use only control/reference.
  require_refused("include/quadtrack/control/follow/fence_box.hpp",
                  "#include \"quadtrack/control/controller.hpp\"", "layer 'control'");
}

TEST_CASE("layer check: a file in no library's folder fails") {
  require_refused("include/quadtrack/nowhere/orphan.hpp", "#pragma once", "in no library's folder");
}

namespace {

// `set(NAME a;b;c)` lines of the layers file, by NAME.
std::map<std::string, std::vector<std::string>> read_layers_file() {
  std::map<std::string, std::vector<std::string>> values;
  std::ifstream in(QUADTRACK_LAYERS_FILE);
  const std::regex set_line(R"(^set\((\w+) ?(.*)\)$)");
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, set_line)) continue;
    std::vector<std::string>& list = values[m[1]];
    std::stringstream items(m[2]);
    for (std::string item; std::getline(items, item, ';');) list.push_back(item);
  }
  return values;
}

// A DEPS entry as docs/architecture.md writes it: `daemon/io`, Asio, spdlog, ...
std::string doc_name(const std::string& dep,
                     const std::map<std::string, std::vector<std::string>>& layers) {
  static const std::map<std::string, std::string> external = {
      {"asio", "Asio"},
      {"spdlog::spdlog", "spdlog"},
      {"Eigen3::Eigen", "Eigen"},
      {"yaml-cpp", "yaml-cpp"},
      {"nlohmann_json::nlohmann_json", "nlohmann-json"},
      {"PkgConfig::PCAP", "libpcap"},
      {"PkgConfig::SYSTEMD", "libsystemd"}};
  if (dep.rfind("quadtrack_", 0) == 0) {
    const auto folder = layers.find("QUADTRACK_LAYER_" + dep.substr(10) + "_FOLDER");
    return folder != layers.end() && !folder->second.empty() ? "`" + folder->second[0] + "`" : dep;
  }
  const auto name = external.find(dep);
  return name != external.end() ? name->second : dep;
}

}  // namespace

TEST_CASE("layer check: docs/architecture.md's layers table is what CMakeLists.txt declares") {
  const auto layers = read_layers_file();
  REQUIRE(layers.count("QUADTRACK_LAYER_NAMES") == 1);
  // Rows "| `folder` | deps | yes/no ... |" of the table under "## Layers".
  std::ifstream doc(QUADTRACK_SOURCE_DIR "/docs/architecture.md");
  std::map<std::string, std::pair<std::string, std::string>> rows;  // folder -> (deps, pure)
  bool in_layers = false;
  const std::regex row(R"(^\| `([a-z/]+)` \| ([^|]*) \| (yes|no)[^|]*\|$)");
  for (std::string line; std::getline(doc, line);) {
    if (line.rfind("## ", 0) == 0) in_layers = line == "## Layers";
    std::smatch m;
    if (in_layers && std::regex_match(line, m, row)) rows[m[1]] = {m[2], m[3]};
  }
  const auto& names = layers.at("QUADTRACK_LAYER_NAMES");
  CHECK(rows.size() == names.size());
  for (const std::string& name : names) {
    const std::string folder = layers.at("QUADTRACK_LAYER_" + name + "_FOLDER").at(0);
    INFO("library " << folder);
    REQUIRE(rows.count(folder) == 1);
    std::string deps;
    for (const std::string& dep : layers.at("QUADTRACK_LAYER_" + name + "_DEPS")) {
      deps += (deps.empty() ? "" : ", ") + doc_name(dep, layers);
    }
    CHECK(rows[folder].first == (deps.empty() ? "-" : deps));
    const bool pure = layers.at("QUADTRACK_LAYER_" + name + "_PURE").at(0) == "TRUE";
    CHECK(rows[folder].second == (pure ? "yes" : "no"));
  }
}
