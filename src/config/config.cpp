#include "quadtrack/config/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <unordered_map>
#include <unordered_set>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "quadtrack/config/bounded_file.hpp"

namespace quadtrack::config {

std::string detail::one_line(const std::string& text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (byte < 0x20 || byte == 0x7f) {
      out += "\\x";
      out += kHex[byte >> 4];
      out += kHex[byte & 0xf];
    } else {
      out += c;
    }
  }
  return out;
}

namespace {

std::vector<std::string> split_key(const std::string& key) {
  // getline drops a last empty component: "a.b." would read as "a.b".
  if (!key.empty() && key.back() == '.') throw ConfigError(key, "empty component in key path");
  std::vector<std::string> parts;
  std::string part;
  std::istringstream stream(key);
  while (std::getline(stream, part, '.')) {
    if (part.empty()) throw ConfigError(key, "empty component in key path");
    parts.push_back(part);
  }
  if (parts.empty()) throw ConfigError(key, "empty key");
  return parts;
}

std::string scalar_text(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

// A value as messages quote it: at most 60 characters.
std::string quoted(const std::string& text) {
  constexpr std::size_t kMaxQuoted = 60;
  if (text.size() <= kMaxQuoted) return "'" + text + "'";
  return "'" + text.substr(0, kMaxQuoted) + "...'";
}

std::string format_number(double value) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << value;
  return out.str();
}

const char* kind_of(const YAML::Node& node) {
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  if (node.IsNull()) return "null";
  return "a scalar";
}

// Rejects a map key that the dotted key paths cannot name.
// `in` says where the key was (" (file.yaml)"), or is empty.
void check_name(const std::string& name, const std::string& where, const std::string& in = "") {
  if (name.empty()) throw ConfigError(where, "empty key" + in);
  if (name.size() > kMaxKeyLength) {
    throw ConfigError(where, "key " + quoted(name) + " is longer than " +
                                 std::to_string(kMaxKeyLength) + " characters" + in);
  }
  if (name.find('.') != std::string::npos) {
    throw ConfigError(where, "key " + quoted(name) + " contains '.' (nest maps instead)" + in);
  }
  // yaml-cpp reads `<<: *base` as a key named "<<", not as a merge: the keys
  // of the base would silently not apply.
  if (name == "<<") {
    throw ConfigError(where, "'<<' (a YAML merge key) is not supported: write the keys out, or "
                             "use a top-level extends" + in);
  }
}

// Records where each YAML document starts; the nodes are built by YAML::Load.
class DocumentStarts final : public YAML::EventHandler {
 public:
  YAML::Mark last;
  void OnDocumentStart(const YAML::Mark& mark) override { last = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// The first YAML document of `text` (null if there is none). A second one
// (after `---`), which yaml-cpp's Load would silently drop, is described in
// `second` (else it is left empty) for the caller to refuse. Throws YAML::Exception.
// Not YAML::LoadAll: yaml-cpp 0.7 (Debian 12) loops forever, allocating, on a
// token no node starts with (a leading ','; jbeder/yaml-cpp#1040, fixed upstream
// by #1319): its parser then returns an empty document without consuming it.
// Here a document that starts where the previous one did is that token, refused.
YAML::Node load_one_document(const std::string& text, std::string& second) {
  second.clear();
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DocumentStarts starts;
  std::vector<YAML::Mark> marks;
  // Three at most: a stuck parser shows by the second or the third.
  while (marks.size() < 3 && parser.HandleNextDocument(starts)) {
    if (!marks.empty() && starts.last.pos == marks.back().pos) {
      const auto pos = static_cast<std::size_t>(std::max(starts.last.pos, 0));
      std::string token = pos < text.size() ? quoted(text.substr(pos, 1)) : "end of text";
      throw YAML::ParserException(starts.last, "no YAML node starts with " + token);
    }
    marks.push_back(starts.last);
  }
  if (marks.size() > 1) {
    second = "a second YAML document at line " + std::to_string(marks[1].line + 1) +
             " ('---' starts one): a config is one document";
  }
  return marks.empty() ? YAML::Node(YAML::NodeType::Null) : YAML::Load(text);
}

// Checks a parsed document so that every other function here can walk it
// without limits: no cyclic alias, every key a unique plain name, depth and
// size (aliases counted expanded) bounded. With `expand`, also returns a copy
// in which no node is shared, so that `set` on one path cannot change another
// (copying is slow in yaml-cpp, so it is done only where an alias may be).
// yaml-cpp maps are linear lists: keys are appended (force_insert) and
// repeats found with a set.
class TreeChecker {
 public:
  TreeChecker(const std::string& origin, std::size_t& values, bool expand)
      : origin_(origin), values_(values), expand_(expand) {}

  YAML::Node check(const YAML::Node& node, const std::string& path, int depth) {
    const std::string& where = path.empty() ? kTop : path;
    if (++values_ > kMaxValues) {
      throw ConfigError(
          where, "more than " + std::to_string(kMaxValues) + " values (aliases expanded)" + in());
    }
    if (!expand_ && !node.IsMap() && !node.IsSequence()) return node;
    if (node.IsScalar()) {
      YAML::Node out(node.Scalar());
      out.SetTag(node.Tag());
      return out;
    }
    if (!node.IsMap() && !node.IsSequence()) return YAML::Node(YAML::NodeType::Null);
    for (const auto& ancestor : ancestors_) {
      if (ancestor.is(node))
        throw ConfigError(where, "alias refers to a node that holds it" + in());
    }
    if (depth >= kMaxDepth) {
      throw ConfigError(where,
                        "nested deeper than " + std::to_string(kMaxDepth) + " levels" + in());
    }
    ancestors_.push_back(node);
    YAML::Node out =
        expand_ ? YAML::Node(node.IsMap() ? YAML::NodeType::Map : YAML::NodeType::Sequence) : node;
    if (node.IsMap()) {
      std::unordered_set<std::string> names;
      for (const auto& item : node) {
        if (!item.first.IsScalar()) {
          throw ConfigError(
              where, std::string("a key is ") + kind_of(item.first) + ", not a plain name" + in());
        }
        const std::string name = item.first.Scalar();
        check_name(name, where, in());
        const std::string child = path.empty() ? name : path + "." + name;
        if (!names.insert(name).second) throw ConfigError(child, "key repeated" + in());
        const YAML::Node value = check(item.second, child, depth + 1);
        if (expand_) out.force_insert(name, value);
      }
    } else {
      std::size_t index = 0;
      for (const auto& item : node) {
        const YAML::Node value =
            check(item, where + "[" + std::to_string(index++) + "]", depth + 1);
        if (expand_) out.push_back(value);
      }
    }
    ancestors_.pop_back();
    return out;
  }

 private:
  static inline const std::string kTop = "config";
  std::string in() const { return " (" + origin_ + ")"; }

  const std::string& origin_;
  std::size_t& values_;
  const bool expand_;
  std::vector<YAML::Node> ancestors_;
};

void collect_leaves(const YAML::Node& node, const std::string& path,
                    std::vector<std::string>& out) {
  if (node.IsMap()) {
    for (const auto& item : node) {
      const std::string& name = item.first.Scalar();  // checked plain names
      collect_leaves(item.second, path.empty() ? name : path + "." + name, out);
    }
  } else if (!path.empty()) {
    out.push_back(path);
  }
}

// `overlay` laid over `base` (both checked maps): keys of both, overlay's
// value winning, maps merged key by key. Indexed so that the cost stays linear.
YAML::Node merged(const YAML::Node& base, const YAML::Node& overlay) {
  std::unordered_map<std::string, YAML::Node> over;
  for (const auto& item : overlay) over.emplace(item.first.Scalar(), item.second);
  YAML::Node out(YAML::NodeType::Map);
  std::unordered_set<std::string> taken;
  for (const auto& item : base) {
    const std::string& name = item.first.Scalar();
    const auto it = over.find(name);
    if (it == over.end()) {
      out.force_insert(name, item.second);
    } else if (item.second.IsMap() && it->second.IsMap()) {
      out.force_insert(name, merged(item.second, it->second));
    } else {
      out.force_insert(name, it->second);
    }
    taken.insert(name);
  }
  for (const auto& item : overlay) {
    if (taken.count(item.first.Scalar()) == 0) out.force_insert(item.first.Scalar(), item.second);
  }
  return out;
}

// A config or `extends` file: a regular file of at most kMaxFileBytes.
// `key` names what asked for the file ("config", or "extends" for a base).
std::string read_bounded(const std::string& path, const std::string& key) {
  std::string text;
  std::string error;
  if (!read_bounded_file(path, kMaxFileBytes, text, error)) throw ConfigError(key, error);
  return text;
}

std::string directory_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

}  // namespace

Config::Config() : root_(YAML::NodeType::Map), origin_("<defaults>") {}

Config Config::from_file(const std::string& path) {
  std::vector<Link> chain;
  std::size_t values = 0;
  return from_file(path, chain, values);
}

Config Config::from_file(const std::string& path, std::vector<Link>& chain, std::size_t& values) {
  const std::string key = chain.empty() ? "config" : "extends";
  // Before the name is used as a C string (cut at the NUL) anywhere.
  if (path.find('\0') != std::string::npos) (void)read_bounded(path, key);
  std::error_code error;
  std::string canonical = std::filesystem::weakly_canonical(path, error).string();
  if (error) canonical = path;
  for (const auto& seen : chain) {
    if (seen.canonical == canonical) {
      std::string cycle;
      for (const auto& link : chain) cycle += link.path + " -> ";
      throw ConfigError("extends", "cycle: " + cycle + path);
    }
  }
  if (static_cast<int>(chain.size()) >= kMaxExtendsDepth) {
    throw ConfigError(
        "extends", "'" + path + "': more than " + std::to_string(kMaxExtendsDepth) + " files deep");
  }
  chain.push_back({path, canonical});
  Config config = parse(read_bounded(path, key), path, values);
  // `extends: other.yaml` (relative to this file): that file first, this one over it.
  const YAML::Node base_name = config.root_["extends"];
  if (base_name.IsDefined()) {
    if (!base_name.IsScalar() || base_name.Scalar().empty())
      throw ConfigError("extends", path + ": expected a file name");
    const std::string base_path = base_name.Scalar().starts_with("/")
                                      ? base_name.Scalar()
                                      : directory_of(path) + "/" + base_name.Scalar();
    Config base = from_file(base_path, chain, values);
    config.root_.remove("extends");
    config.root_ = merged(base.root_, config.root_);
  }
  chain.pop_back();
  return config;
}

Config Config::from_string(const std::string& yaml_text, const std::string& origin) {
  std::size_t values = 0;
  return parse(yaml_text, origin, values);
}

Config Config::parse(const std::string& yaml_text, const std::string& origin, std::size_t& values) {
  if (yaml_text.size() > kMaxFileBytes) {
    throw ConfigError("config",
                      origin + ": larger than " + std::to_string(kMaxFileBytes) + " bytes");
  }
  YAML::Node root;
  std::string second;
  try {
    root = load_one_document(yaml_text, second);
  } catch (const YAML::Exception& error) {
    throw ConfigError("config", origin + ": YAML error at line " +
                                    std::to_string(error.mark.line + 1) + ": " + error.msg);
  }
  if (!second.empty()) throw ConfigError("config", origin + ": " + second);
  if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
  if (!root.IsMap()) throw ConfigError("config", origin + ": top level must be a map");
  Config config;
  config.origin_ = origin;
  // No '*' in the text: no alias, so no node is shared and no copy is needed.
  // Checked first without copying, so that an alias bomb fails fast.
  config.root_ = TreeChecker(origin, values, false).check(root, "", 0);
  if (yaml_text.find('*') != std::string::npos) {
    std::size_t copied = 0;
    config.root_ = TreeChecker(origin, copied, true).check(root, "", 0);
  }
  return config;
}

void Config::set(const std::string& dotted_key, const std::string& value) {
  const auto parts = split_key(dotted_key);
  for (const auto& part : parts) check_name(part, dotted_key);
  // from_file follows `extends` and removes it; set afterwards, it would be ignored.
  if (parts.front() == "extends") {
    throw ConfigError(dotted_key, "only a config file extends another (not --set or QUADTRACK_SET)");
  }
  if (static_cast<int>(parts.size()) > kMaxDepth) {
    throw ConfigError(dotted_key, "nested deeper than " + std::to_string(kMaxDepth) + " levels");
  }
  if (value.size() > kMaxFileBytes) {
    throw ConfigError(dotted_key,
                      "override value larger than " + std::to_string(kMaxFileBytes) + " bytes");
  }
  YAML::Node loaded;
  std::string second;
  try {
    loaded = load_one_document(value, second);
  } catch (const YAML::Exception& error) {
    throw ConfigError(dotted_key,
                      "cannot parse override value " + quoted(value) + ": " + error.msg);
  }
  if (!second.empty()) throw ConfigError(dotted_key, "override value holds " + second);
  std::size_t values = 0;
  const YAML::Node parsed = TreeChecker("--set " + dotted_key, values, true)
                                .check(loaded, dotted_key, static_cast<int>(parts.size()));
  // yaml-cpp nodes are handles: walk by reassignment on fresh handles.
  std::vector<YAML::Node> chain{root_};
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node child = chain.back()[parts[i]];
    if (!child.IsDefined() || child.IsNull()) {
      chain.back()[parts[i]] = YAML::Node(YAML::NodeType::Map);
      child = chain.back()[parts[i]];
    } else if (!child.IsMap()) {
      throw ConfigError(dotted_key, "'" + parts[i] + "' is not a map");
    }
    chain.push_back(child);
  }
  chain.back()[parts.back()] = parsed;
}

void Config::set_assignment(const std::string& assignment) {
  // An empty one has no key to name: the message names the option.
  if (assignment.empty()) throw ConfigError("--set", "empty override, expected key=value");
  const auto equals = assignment.find('=');
  if (equals == std::string::npos || equals == 0)
    throw ConfigError(assignment, "override must be key=value");
  set(assignment.substr(0, equals), assignment.substr(equals + 1));
}

void Config::apply_environment(const char* variable) {
  const char* value = std::getenv(variable);
  if (value == nullptr) return;
  std::istringstream stream(value);
  std::string item;
  while (std::getline(stream, item, ';')) {
    if (!item.empty()) set_assignment(item);
  }
}

YAML::Node Config::lookup(const std::string& key) const {
  const auto parts = split_key(key);
  std::vector<YAML::Node> chain{root_};
  for (const auto& part : parts) {
    const YAML::Node& current = chain.back();  // const: lookups never insert
    if (!current.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    YAML::Node child = current[part];
    if (!child.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    chain.push_back(child);
  }
  return chain.back();
}

void Config::mark_read(const std::string& key, const YAML::Node& default_value) const {
  read_keys_.insert(key);
  defaults_asked_.emplace(key, default_value);
}

bool Config::has(const std::string& key) const {
  const YAML::Node node = lookup(key);
  return node.IsDefined() && !node.IsNull();
}

double Config::get_double(const std::string& key, double default_value, double min,
                          double max) const {
  mark_read(key, YAML::Node(default_value));
  const YAML::Node node = lookup(key);
  double value = default_value;
  if (node.IsDefined() && !node.IsNull()) {
    if (!node.IsScalar()) throw ConfigError(key, "expected a number");
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(key, "expected a number, got " + quoted(scalar_text(node)));
    }
  }
  if (!std::isfinite(value)) throw ConfigError(key, "must be finite, got " + format_number(value));
  if (value < min || value > max) {
    throw ConfigError(key, format_number(value) + " is out of range [" + format_number(min) + ", " +
                               format_number(max) + "]");
  }
  return value;
}

int Config::get_int(const std::string& key, int default_value, int min, int max) const {
  mark_read(key, YAML::Node(default_value));
  const YAML::Node node = lookup(key);
  long long value = default_value;
  if (node.IsDefined() && !node.IsNull()) {
    if (!node.IsScalar()) throw ConfigError(key, "expected an integer");
    try {
      value = node.as<long long>();
    } catch (const YAML::Exception&) {
      throw ConfigError(key, "expected an integer, got " + quoted(scalar_text(node)));
    }
  }
  if (value < min || value > max) {
    throw ConfigError(key, std::to_string(value) + " is out of range [" + std::to_string(min) +
                               ", " + std::to_string(max) + "]");
  }
  return static_cast<int>(value);
}

bool Config::get_bool(const std::string& key, bool default_value) const {
  mark_read(key, YAML::Node(default_value));
  const YAML::Node node = lookup(key);
  if (!node.IsDefined() || node.IsNull()) return default_value;
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    throw ConfigError(key, "expected true or false, got " + quoted(scalar_text(node)));
  }
}

std::string Config::get_string(const std::string& key, const std::string& default_value) const {
  mark_read(key, YAML::Node(default_value));
  const YAML::Node node = lookup(key);
  if (!node.IsDefined() || node.IsNull()) return default_value;
  if (!node.IsScalar()) throw ConfigError(key, "expected a string");
  return node.Scalar();
}

std::string Config::get_path(const std::string& key, const std::string& default_value) const {
  const std::string file = get_string(key, default_value);
  if (file.empty() || file.front() == '/' || origin_.empty() || origin_.front() == '<') return file;
  const auto slash = origin_.rfind('/');
  return slash == std::string::npos ? file : origin_.substr(0, slash + 1) + file;
}

std::string Config::get_enum(const std::string& key, const std::string& default_value,
                             std::initializer_list<std::string_view> allowed) const {
  return get_enum(key, default_value, std::vector<std::string_view>(allowed));
}

std::string Config::get_enum(const std::string& key, const std::string& default_value,
                             const std::vector<std::string_view>& allowed) const {
  const std::string value = get_string(key, default_value);
  std::string names;
  for (const auto& name : allowed) {
    if (name == value) return value;
    names += (names.empty() ? "" : " | ") + std::string(name);
  }
  throw ConfigError(key, quoted(value) + " is not one of " + names);
}

std::vector<double> Config::get_doubles(const std::string& key,
                                        const std::vector<double>& default_value, double min,
                                        double max) const {
  mark_read(key, YAML::Node(default_value));
  const YAML::Node node = lookup(key);
  if (!node.IsDefined() || node.IsNull()) return default_value;
  if (!node.IsSequence() || node.size() != default_value.size()) {
    throw ConfigError(key, "expected a list of " + std::to_string(default_value.size()) +
                               " numbers, got " + quoted(scalar_text(node)));
  }
  std::vector<double> values;
  for (size_t i = 0; i < node.size(); ++i) {
    double value = 0;
    try {
      value = node[i].as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(key, "element " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(value) || value < min || value > max) {
      throw ConfigError(key, "element " + std::to_string(i) + " = " + format_number(value) +
                                 " is out of range [" + format_number(min) + ", " +
                                 format_number(max) + "]");
    }
    values.push_back(value);
  }
  return values;
}

YAML::Node Config::node(const std::string& key) const {
  mark_read(key, YAML::Node(YAML::NodeType::Undefined));
  return lookup(key);
}

std::vector<std::string> Config::keys(const std::string& key) const {
  const YAML::Node map = key.empty() ? root_ : lookup(key);
  std::vector<std::string> names;
  if (!map.IsDefined() || !map.IsMap()) return names;
  for (const auto& item : map) names.push_back(item.first.Scalar());  // checked plain names
  return names;
}

std::vector<std::string> Config::unread_keys(const std::string& prefix) const {
  std::vector<std::string> leaves;
  const YAML::Node start = prefix.empty() ? root_ : lookup(prefix);
  if (!start.IsDefined()) return {};
  collect_leaves(start, prefix, leaves);
  std::vector<std::string> unread;
  for (const auto& leaf : leaves) {
    bool read = false;
    // A leaf counts as read if it or one of its ancestors was read.
    for (std::string path = leaf;; path = path.substr(0, path.rfind('.'))) {
      if (read_keys_.count(path) != 0) {
        read = true;
        break;
      }
      if (path.find('.') == std::string::npos) break;
    }
    if (!read) unread.push_back(leaf);
  }
  return unread;
}

void Config::reject_unknown(std::initializer_list<std::string_view> prefixes) const {
  for (const auto& prefix : prefixes) {
    // A section given as a scalar or a list (`control: 5`): every getter below
    // it found nothing and returned its default.
    std::string path;
    for (const auto& part : split_key(std::string(prefix))) {
      path += (path.empty() ? "" : ".") + part;
      const YAML::Node node = lookup(path);
      if (!node.IsDefined() || node.IsNull()) break;
      if (!node.IsMap()) throw ConfigError(path, std::string("expected a map, got ") + kind_of(node));
    }
    for (const auto& key : unread_keys(std::string(prefix))) {
      // The same below the prefix: a getter asked for keys inside this one.
      const auto below = read_keys_.lower_bound(key + ".");
      if (below != read_keys_.end() && below->starts_with(key + ".")) {
        const YAML::Node node = lookup(key);
        if (node.IsNull()) continue;  // `tpc:` left empty: its keys are absent, their defaults
        throw ConfigError(key, std::string("expected a map, got ") + kind_of(node));
      }
      throw ConfigError(key, "unknown key (misspelt?)");
    }
  }
}

void Config::reject_unknown_sections() const {
  for (const auto& item : root_) {
    const std::string& name = item.first.Scalar();  // checked plain names
    if (std::find(std::begin(kSections), std::end(kSections), name) != std::end(kSections))
      continue;
    std::string known;
    for (const auto& section : kSections)
      known += (known.empty() ? "" : ", ") + std::string(section);
    throw ConfigError(name, "unknown section (misspelt?): the sections are " + known);
  }
}

Config Config::clone() const {
  Config copy;
  copy.root_ = YAML::Clone(root_);
  copy.origin_ = origin_;
  return copy;
}

std::string Config::dump() const {
  YAML::Emitter out;
  out << root_;
  return out.c_str();
}

Config load_layered(const std::string& path, const std::vector<std::string>& assignments) {
  Config config = path.empty() ? Config() : Config::from_file(path);
  config.apply_environment();
  for (const auto& assignment : assignments) config.set_assignment(assignment);
  config.reject_unknown_sections();
  return config;
}

}  // namespace quadtrack::config
