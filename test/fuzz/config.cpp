// Fuzz target: the config loader and every program's whole validation, as
// `quadtrackd --check-config`, `quadtrack-sim run` and `quadtrack-sim serve`
// run it before they start (Config, the sections check of load_layered, each
// program's from_config and reject_unknown for its sections), on a YAML text.
// Leading lines "#set key=value" (YAML comments) are also applied as --set
// overrides. Checks: the config loads, or fails with a ConfigError whose
// message is one line that starts with the key it names; no other exception
// escapes (the daemon would die instead of exiting 78). A config that loads
// has only known sections at its top level (a misspelt `geofense:` would drop
// the whole geofence). A config of printable ASCII that loads loads again from
// its own dump (yaml-cpp writes other bytes as escapes that read back as other
// characters: a key of 120 bytes \xff becomes 240).
#include "quadtrack/config/config.hpp"

#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_check.hpp"
#include "support/config_programs.hpp"

namespace {

using quadtrack::config::Config;
using quadtrack::config::ConfigError;

// The leading "#set key=value" lines of the text.
std::vector<std::string> overrides(std::string_view text) {
  constexpr std::string_view kPrefix = "#set ";
  std::vector<std::string> sets;
  while (text.starts_with(kPrefix)) {
    const auto end = text.find('\n');
    sets.emplace_back(text.substr(kPrefix.size(), end == std::string_view::npos
                                                      ? std::string_view::npos
                                                      : end - kPrefix.size()));
    if (end == std::string_view::npos) break;
    text.remove_prefix(end + 1);
  }
  return sets;
}

// Everything the programs validate before they start (support/config_programs.hpp).
void check_config(const Config& config) {
  config.reject_unknown_sections();
  for (const auto& program : quadtrack::test::config_programs()) program.validate(config);
}

// A config that loaded: its top-level keys, read back from its dump, are sections.
void check_sections(const std::string& dump) {
  const YAML::Node root = YAML::Load(dump);
  FUZZ_CHECK(root.IsMap() || root.IsNull());
  if (!root.IsMap()) return;
  for (const auto& item : root) {
    const std::string name = item.first.Scalar();
    bool known = false;
    for (const auto& section : quadtrack::config::kSections) known = known || section == name;
    if (!known) std::fprintf(stderr, "unknown section loaded: '%s'\n", name.c_str());
    FUZZ_CHECK(known);
  }
}

bool printable(std::string_view text) {
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if ((byte < 0x20 && c != '\n' && c != '\t') || byte >= 0x7f) return false;
  }
  return true;
}

void check_error(const ConfigError& error) {
  const std::string_view what = error.what();
  FUZZ_CHECK(!error.key().empty());
  FUZZ_CHECK(what.find('\n') == std::string_view::npos &&
             what.find('\r') == std::string_view::npos);
  const std::string prefix = quadtrack::config::detail::one_line(error.key()) + ": ";
  FUZZ_CHECK(what.starts_with(prefix) && what.size() > prefix.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::string dump;
  try {
    Config config = Config::from_string(text, "fuzz.yaml");
    for (const auto& assignment : overrides(text)) config.set_assignment(assignment);
    check_config(config);
    dump = config.dump();
  } catch (const ConfigError& error) {
    check_error(error);
    return 0;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "not a ConfigError: %s\n", error.what());
    FUZZ_CHECK(!"only ConfigError may escape the config loader");
  } catch (...) {
    FUZZ_CHECK(!"only ConfigError may escape the config loader");
  }
  try {
    check_sections(dump);
  } catch (const YAML::Exception& error) {
    std::fprintf(stderr, "the dump of a loaded config does not parse: %s\n", error.what());
    FUZZ_CHECK(!"a loaded config's dump parses");
  }
  if (!printable(text)) return 0;
  try {
    check_config(Config::from_string(dump, "fuzz-dump.yaml"));
  } catch (const ConfigError& error) {
    std::fprintf(stderr, "the dump of a valid config fails: %s\n", error.what());
    FUZZ_CHECK(!"a valid config's dump loads");
  }
  return 0;
}
