#include "quadtrack/config/schema.hpp"

#include <algorithm>
#include <stdexcept>

namespace quadtrack::config {

const char* to_string(KeyType type) {
  switch (type) {
    case KeyType::kBool:
      return "bool";
    case KeyType::kInt:
      return "int";
    case KeyType::kNumber:
      return "number";
    case KeyType::kNumbers:
      return "numbers";
    case KeyType::kString:
      return "string";
    case KeyType::kPath:
      return "path";
    case KeyType::kEnum:
      return "enum";
  }
  return "?";
}

std::vector<std::string_view> choices_of(const Key& key) {
  std::string_view choices = key.choices;
  std::vector<std::string_view> out;
  while (true) {
    const auto bar = choices.find('|');
    out.push_back(choices.substr(0, bar));
    if (bar == std::string_view::npos) return out;
    choices.remove_prefix(bar + 1);
  }
}

YAML::Node default_node(const Key& key) {
  switch (key.type) {
    case KeyType::kBool:
      return YAML::Node(key.number != 0);
    case KeyType::kInt:
      return YAML::Node(static_cast<int>(key.number));
    case KeyType::kNumber:
      return YAML::Node(key.number);
    case KeyType::kNumbers:
      return YAML::Node(std::vector<double>(key.list.begin(), key.list.begin() + key.list_size));
    case KeyType::kString:
    case KeyType::kPath:
    case KeyType::kEnum:
      return YAML::Node(std::string(key.text));
  }
  return YAML::Node();
}

SchemaReader::SchemaReader(const Config& config, const Schema& schema, std::string prefix)
    : config_(config), schema_(schema), prefix_(std::move(prefix)) {}

const Key& SchemaReader::entry(std::string_view name, KeyType type) const {
  const Key* key = schema_.find(name);
  if (key == nullptr) {
    throw std::logic_error("config schema " + std::string(schema_.component) + " has no key " +
                           std::string(name));
  }
  if (key->type != type) {
    throw std::logic_error("config schema " + std::string(schema_.component) + ": " +
                           std::string(name) + " is a " + to_string(key->type) + ", read as a " +
                           to_string(type));
  }
  return *key;
}

std::string SchemaReader::key(std::string_view name) const {
  return prefix_.empty() ? std::string(name) : prefix_ + "." + std::string(name);
}

bool SchemaReader::flag(std::string_view name) const {
  return config_.get_bool(key(name), entry(name, KeyType::kBool).number != 0);
}

int SchemaReader::integer(std::string_view name) const {
  const Key& k = entry(name, KeyType::kInt);
  return config_.get_int(key(name), static_cast<int>(k.number), static_cast<int>(k.min),
                         static_cast<int>(k.max));
}

int SchemaReader::integer(std::string_view name, int min, int max) const {
  const Key& k = entry(name, KeyType::kInt);
  return config_.get_int(key(name), static_cast<int>(k.number),
                         std::max(min, static_cast<int>(k.min)),
                         std::min(max, static_cast<int>(k.max)));
}

double SchemaReader::number(std::string_view name) const {
  const Key& k = entry(name, KeyType::kNumber);
  return config_.get_double(key(name), k.number, k.min, k.max);
}

double SchemaReader::number(std::string_view name, double min, double max) const {
  const Key& k = entry(name, KeyType::kNumber);
  return config_.get_double(key(name), k.number, std::max(min, k.min), std::min(max, k.max));
}

double SchemaReader::number_defaulting(std::string_view name, double default_value) const {
  const Key& k = entry(name, KeyType::kNumber);
  return config_.get_double(key(name), default_value, k.min, k.max);
}

std::vector<double> SchemaReader::numbers(std::string_view name) const {
  const Key& k = entry(name, KeyType::kNumbers);
  return config_.get_doubles(
      key(name), std::vector<double>(k.list.begin(), k.list.begin() + k.list_size), k.min, k.max);
}

std::string SchemaReader::text(std::string_view name) const {
  return config_.get_string(key(name), std::string(entry(name, KeyType::kString).text));
}

std::string SchemaReader::path(std::string_view name) const {
  return config_.get_path(key(name), std::string(entry(name, KeyType::kPath).text));
}

std::string SchemaReader::choice(std::string_view name) const {
  const Key& k = entry(name, KeyType::kEnum);
  return config_.get_enum(key(name), std::string(k.text), choices_of(k));
}

}  // namespace quadtrack::config
