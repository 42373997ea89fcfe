// docs/architecture.md against the tree, for the claims a reader builds on:
// - the per-tick API table: each call it names is declared by the class it names,
//   with the parameter types (or count) and the result type it gives;
// - "nothing reads a clock itself": no source of a pure layer (CMake's PURE
//   libraries) calls now() on a clock, but the exceptions listed below with why.
// (The thread list is checked against a running quadtrackd: test_daemon_threads.)
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\n");
  const auto e = s.find_last_not_of(" \t\n");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

std::string squeeze(const std::string& s) {
  std::string out;
  for (char c : s)
    if (c != ' ' && c != '\n' && c != '\t') out += c;
  return out;
}

std::vector<std::string> split_params(const std::string& list) {
  std::vector<std::string> out;
  int depth = 0;
  std::string cur;
  for (char c : list) {
    if (c == '<' || c == '(') ++depth;
    if (c == '>' || c == ')') --depth;
    if (c == ',' && depth == 0) {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!trim(cur).empty()) out.push_back(trim(cur));
  return out;
}

// A declared parameter's type: without its default and its name.
std::string param_type(std::string p) {
  if (const auto eq = p.find('='); eq != std::string::npos) p = trim(p.substr(0, eq));
  std::smatch m;
  static const std::regex named(R"(^(.*[\s&*>])([A-Za-z_]\w*)$)");
  if (std::regex_match(p, m, named)) return squeeze(m[1]);
  return squeeze(p);
}

struct Declaration {
  std::string result;                // the word before the name
  std::vector<std::string> params;   // types
  std::size_t defaulted = 0;         // the last ones have a default
};

// Every declaration `name(...)` in `text` (a class body or a header).
std::vector<Declaration> declarations(const std::string& text, const std::string& name) {
  std::vector<Declaration> out;
  const std::regex call("([\\w:<>]+)[&*]?\\s+" + name + "\\(");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), call); it != std::sregex_iterator();
       ++it) {
    const std::size_t open = static_cast<std::size_t>(it->position(0) + it->length(0));
    int depth = 1;
    std::size_t i = open;
    for (; i < text.size() && depth > 0; ++i) {
      if (text[i] == '(') ++depth;
      if (text[i] == ')') --depth;
    }
    Declaration d;
    d.result = (*it)[1];
    for (const auto& p : split_params(text.substr(open, i - 1 - open))) {
      d.params.push_back(param_type(p));
      if (p.find('=') != std::string::npos) ++d.defaulted;
    }
    out.push_back(d);
  }
  return out;
}

// The header under include/quadtrack that declares `class name {`, and that class's body.
bool find_class(const std::string& name, std::string& header, std::string& body) {
  const std::regex head("class " + name + "( final)? \\{");
  for (const auto& entry : fs::recursive_directory_iterator(QUADTRACK_SOURCE_DIR "/include/quadtrack")) {
    if (entry.path().extension() != ".hpp") continue;
    const std::string text = read(entry.path());
    std::smatch m;
    if (!std::regex_search(text, m, head)) continue;
    header = text;
    const std::size_t from = static_cast<std::size_t>(m.position(0));
    const auto end = text.find("\n};", from);
    body = text.substr(from, end == std::string::npos ? std::string::npos : end - from);
    return true;
  }
  return false;
}

}  // namespace

TEST_CASE("docs: architecture.md's per-tick API table names calls the classes declare") {
  const std::string doc = read(QUADTRACK_SOURCE_DIR "/docs/architecture.md");
  const auto begin = doc.find("## The per-tick API");
  REQUIRE(begin != std::string::npos);
  const auto end = doc.find("\n## ", begin + 1);
  std::istringstream rows(doc.substr(begin, end - begin));
  const std::regex row(R"(^\| (`[^|]+`) \| (.+) \|$)");
  const std::regex quoted("`([^`]+)`");
  int classes = 0, calls = 0;
  for (std::string line; std::getline(rows, line);) {
    std::smatch m;
    if (!std::regex_match(line, m, row)) continue;
    const std::string names = m[1], api = m[2];
    for (auto c = std::sregex_iterator(names.begin(), names.end(), quoted); c != std::sregex_iterator(); ++c) {
      std::string cls = (*c)[1];
      cls = cls.substr(cls.rfind(':') + 1);  // control::Controller -> Controller
      std::string header, body;
      INFO(line);
      REQUIRE(find_class(cls, header, body));
      ++classes;
      for (auto q = std::sregex_iterator(api.begin(), api.end(), quoted); q != std::sregex_iterator(); ++q) {
        const std::string form = (*q)[1];
        std::smatch f;
        static const std::regex with_call(R"(^(?:(\w+) )?(\w+)\((.*)\)$)");
        static const std::regex bare(R"(^(?!k[A-Z])[a-z_]\w*$)");
        static const std::regex constant(R"(^k[A-Z]\w*$)");
        INFO(cls << ": " << form);
        if (std::regex_match(form, f, with_call)) {
          const std::string result = f[1], name = f[2];
          const auto wanted = split_params(f[3]);
          // A method of the class, or (for the free helpers a row names) of its header.
          auto found = declarations(body, name);
          if (found.empty()) found = declarations(header, name);
          bool match = false;
          for (const auto& d : found) {
            // The doc may leave out parameters that have defaults.
            if (wanted.size() > d.params.size() || wanted.size() < d.params.size() - d.defaulted)
              continue;
            if (!result.empty() && d.result != result) continue;
            bool types = true;
            for (std::size_t i = 0; i < wanted.size(); ++i) {
              const bool typed = wanted[i].find_first_of("&*") != std::string::npos ||
                                 wanted[i].rfind("const ", 0) == 0;
              if (typed && squeeze(wanted[i]) != d.params[i]) types = false;
            }
            match = match || types;
          }
          CHECK(match);
          ++calls;
        } else if (std::regex_match(form, bare)) {
          CHECK(header.find(form + "(") != std::string::npos);  // a method or a helper
          ++calls;
        } else if (std::regex_match(form, constant)) {
          CHECK(header.find(form) != std::string::npos);  // a constant of the header
        }
      }
    }
  }
  CHECK(classes >= 10);
  CHECK(calls >= 25);
}

TEST_CASE("docs: nothing in a pure layer reads a clock - but the exceptions listed") {
  // Exceptions, each with why: measuring one's own compute time (reported, never
  // an input of what is computed), and the wall-clock stamp the VRPN wire
  // format carries (called by the I/O modules only).
  const std::map<std::string, std::string> allowed = {
      {"src/control/nmpc/nmpc_solver.cpp", "the solver's compute time, reported (as CGMRES v2)"},
      {"include/quadtrack/mocap/wall_time.hpp", "VRPN's wall-clock stamps, for the I/O modules"},
  };
  const std::string cmake = read(QUADTRACK_SOURCE_DIR "/CMakeLists.txt");
  const std::regex pure(R"(quadtrack_add_library\(([\w/]+) PURE)");
  const std::regex reads_clock(R"((steady_clock|system_clock|high_resolution_clock|Clock)::now\s*\()");
  std::set<std::string> layers;
  for (auto it = std::sregex_iterator(cmake.begin(), cmake.end(), pure); it != std::sregex_iterator(); ++it)
    layers.insert((*it)[1]);
  REQUIRE(layers.count("daemon") == 1);
  REQUIRE(layers.count("control") == 1);
  int files = 0;
  for (const auto& layer : layers) {
    for (const std::string root : {"src/", "include/quadtrack/"}) {
      const fs::path dir = fs::path(QUADTRACK_SOURCE_DIR) / (root + layer);
      if (!fs::is_directory(dir)) continue;
      for (const auto& entry : fs::directory_iterator(dir)) {  // a sub-folder is its own layer
        if (!entry.is_regular_file()) continue;
        const std::string relative = root + layer + "/" + entry.path().filename().string();
        ++files;
        if (allowed.count(relative)) continue;
        const std::string text = read(entry.path());
        INFO(relative);
        CHECK_FALSE(std::regex_search(text, reads_clock));
      }
    }
  }
  CHECK(files > 100);
}
