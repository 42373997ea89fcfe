#include "quadtrack/config/config.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace quadtrack::config {
namespace {

std::vector<std::string> split_key(const std::string& key) {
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

std::string format_number(double value) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  out << value;
  return out.str();
}

void collect_leaves(const YAML::Node& node, const std::string& path,
                    std::vector<std::string>& out) {
  if (node.IsMap()) {
    for (const auto& item : node) {
      const std::string name = item.first.as<std::string>();
      collect_leaves(item.second, path.empty() ? name : path + "." + name, out);
    }
  } else if (!path.empty()) {
    out.push_back(path);
  }
}

// Copies every key of `overlay` into `base`, recursing into maps.
void deep_merge(YAML::Node base, const YAML::Node& overlay) {
  for (const auto& item : overlay) {
    const std::string name = item.first.as<std::string>();
    YAML::Node existing = base[name];
    if (item.second.IsMap() && existing.IsDefined() && existing.IsMap()) {
      deep_merge(existing, item.second);
    } else {
      base[name] = YAML::Clone(item.second);
    }
  }
}

std::string directory_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

}  // namespace

Config::Config() : root_(YAML::NodeType::Map), origin_("<defaults>") {}

Config Config::from_file(const std::string& path) { return from_file(path, 0); }

Config Config::from_file(const std::string& path, int depth) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config", "cannot read file '" + path + "'");
  std::stringstream text;
  text << in.rdbuf();
  Config config = from_string(text.str(), path);
  // `extends: other.yaml` (relative to this file): that file first, this one over it.
  const YAML::Node base_name = config.root_["extends"];
  if (base_name.IsDefined()) {
    if (!base_name.IsScalar()) throw ConfigError("extends", path + ": expected a file name");
    if (depth >= 8) throw ConfigError("extends", path + ": too deeply nested");
    const std::string base_path = base_name.Scalar().starts_with("/")
                                      ? base_name.Scalar()
                                      : directory_of(path) + "/" + base_name.Scalar();
    Config base = from_file(base_path, depth + 1);
    config.root_.remove("extends");
    deep_merge(base.root_, config.root_);
    config.root_ = base.root_;
  }
  return config;
}

Config Config::from_string(const std::string& yaml_text, const std::string& origin) {
  Config config;
  config.origin_ = origin;
  try {
    YAML::Node root = YAML::Load(yaml_text);
    if (root.IsNull()) root = YAML::Node(YAML::NodeType::Map);
    if (!root.IsMap()) throw ConfigError("config", origin + ": top level must be a map");
    config.root_ = root;
  } catch (const YAML::Exception& error) {
    throw ConfigError("config", origin + ": YAML error at line " +
                                    std::to_string(error.mark.line + 1) + ": " + error.msg);
  }
  return config;
}

void Config::set(const std::string& dotted_key, const std::string& value) {
  const auto parts = split_key(dotted_key);
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& error) {
    throw ConfigError(dotted_key, "cannot parse override value '" + value + "': " + error.msg);
  }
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

void Config::mark_read(const std::string& key) const { read_keys_.insert(key); }

bool Config::has(const std::string& key) const {
  const YAML::Node node = lookup(key);
  return node.IsDefined() && !node.IsNull();
}

double Config::get_double(const std::string& key, double default_value, double min,
                          double max) const {
  mark_read(key);
  const YAML::Node node = lookup(key);
  double value = default_value;
  if (node.IsDefined() && !node.IsNull()) {
    if (!node.IsScalar()) throw ConfigError(key, "expected a number");
    try {
      value = node.as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(key, "expected a number, got '" + scalar_text(node) + "'");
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
  mark_read(key);
  const YAML::Node node = lookup(key);
  long long value = default_value;
  if (node.IsDefined() && !node.IsNull()) {
    if (!node.IsScalar()) throw ConfigError(key, "expected an integer");
    try {
      value = node.as<long long>();
    } catch (const YAML::Exception&) {
      throw ConfigError(key, "expected an integer, got '" + scalar_text(node) + "'");
    }
  }
  if (value < min || value > max) {
    throw ConfigError(key, std::to_string(value) + " is out of range [" + std::to_string(min) +
                               ", " + std::to_string(max) + "]");
  }
  return static_cast<int>(value);
}

bool Config::get_bool(const std::string& key, bool default_value) const {
  mark_read(key);
  const YAML::Node node = lookup(key);
  if (!node.IsDefined() || node.IsNull()) return default_value;
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    throw ConfigError(key, "expected true or false, got '" + scalar_text(node) + "'");
  }
}

std::string Config::get_string(const std::string& key, const std::string& default_value) const {
  mark_read(key);
  const YAML::Node node = lookup(key);
  if (!node.IsDefined() || node.IsNull()) return default_value;
  if (!node.IsScalar()) throw ConfigError(key, "expected a string");
  return node.Scalar();
}

std::string Config::get_enum(const std::string& key, const std::string& default_value,
                             std::initializer_list<std::string_view> allowed) const {
  const std::string value = get_string(key, default_value);
  std::string names;
  for (const auto& name : allowed) {
    if (name == value) return value;
    names += (names.empty() ? "" : " | ") + std::string(name);
  }
  throw ConfigError(key, "'" + value + "' is not one of " + names);
}

std::vector<double> Config::get_doubles(const std::string& key,
                                        const std::vector<double>& default_value, double min,
                                        double max) const {
  mark_read(key);
  const YAML::Node node = lookup(key);
  if (!node.IsDefined() || node.IsNull()) return default_value;
  if (!node.IsSequence() || node.size() != default_value.size()) {
    throw ConfigError(key, "expected a list of " + std::to_string(default_value.size()) +
                               " numbers, got '" + scalar_text(node) + "'");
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
  mark_read(key);
  return lookup(key);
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
    const auto unread = unread_keys(std::string(prefix));
    if (!unread.empty()) throw ConfigError(unread.front(), "unknown key (misspelt?)");
  }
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
  return config;
}

}  // namespace quadtrack::config
