// A component's config schema: one table of the keys it reads, each with its
// type, default, range, unit and a one-line doc. It is the one place a key is
// written:
// - from_config reads through a SchemaReader, which takes the default and the
//   range from the table (messages as Config's getters give them: key, value, limit);
// - the Settings struct's member defaults are the table's, looked up at compile
//   time (Schema::number and friends are consteval: a misspelt name does not build);
// - quadtrackd --print-schema prints every table as JSON (daemon/app/daemon_schema.hpp)
//   for the Python tools; quadtrackctl includes its table;
// - test/docs holds config/default.yaml (default, unit, range) to the tables.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "quadtrack/config/config.hpp"

namespace quadtrack::config {

enum class KeyType : std::uint8_t { kBool, kInt, kNumber, kNumbers, kString, kPath, kEnum };
const char* to_string(KeyType type);

// The longest list a kNumbers default holds.
inline constexpr std::size_t kMaxListDefault = 8;

struct Key {
  std::string_view name;  // below the component's prefix, dotted: "x.kp"
  KeyType type = KeyType::kNumber;
  double number = 0;                           // default of kBool (0, 1), kInt, kNumber
  std::string_view text;                       // default of kString, kPath, kEnum
  std::array<double, kMaxListDefault> list{};  // default of kNumbers ...
  std::size_t list_size = 0;                   // ... and its (fixed) length
  double min = 0;                              // kInt, kNumber, kNumbers (each element)
  double max = 0;
  std::string_view choices;  // kEnum: "a|b|c"
  // A bound that is another key, as the docs write it ("[0, period_ms]"):
  // min and max are then the outer range, the reader narrows it at run time.
  std::string_view bounds;
  std::string_view unit;  // "" for none (or a type without one)
  std::string_view doc;
};

// Builders, so that a table reads as one row per key.
constexpr Key flag(std::string_view name, bool value, std::string_view doc) {
  Key k;
  k.name = name;
  k.type = KeyType::kBool;
  k.number = value ? 1 : 0;
  k.doc = doc;
  return k;
}
constexpr Key integer(std::string_view name, int value, int min, int max, std::string_view unit,
                      std::string_view doc) {
  Key k;
  k.name = name;
  k.type = KeyType::kInt;
  k.number = value;
  k.min = min;
  k.max = max;
  k.unit = unit;
  k.doc = doc;
  return k;
}
constexpr Key number(std::string_view name, double value, double min, double max,
                     std::string_view unit, std::string_view doc) {
  Key k = integer(name, 0, 0, 0, unit, doc);
  k.type = KeyType::kNumber;
  k.number = value;
  k.min = min;
  k.max = max;
  return k;
}
constexpr Key numbers(std::string_view name, std::initializer_list<double> value, double min,
                      double max, std::string_view unit, std::string_view doc) {
  Key k = number(name, 0, min, max, unit, doc);
  k.type = KeyType::kNumbers;
  if (value.size() > kMaxListDefault) throw "a list default longer than kMaxListDefault";
  for (const double v : value) k.list[k.list_size++] = v;
  return k;
}
constexpr Key text(std::string_view name, std::string_view value, std::string_view doc) {
  Key k;
  k.name = name;
  k.type = KeyType::kString;
  k.text = value;
  k.doc = doc;
  return k;
}
constexpr Key path(std::string_view name, std::string_view value, std::string_view doc) {
  Key k = text(name, value, doc);
  k.type = KeyType::kPath;
  return k;
}
constexpr Key choice(std::string_view name, std::string_view value, std::string_view choices,
                     std::string_view doc) {
  Key k = text(name, value, doc);
  k.type = KeyType::kEnum;
  k.choices = choices;
  return k;
}

// `key` with a range that depends on another key (Key::bounds).
constexpr Key within(Key key, std::string_view bounds) {
  key.bounds = bounds;
  return key;
}

struct Schema {
  std::string_view component;  // what it configures, for --print-schema
  std::span<const Key> keys;

  constexpr const Key* find(std::string_view name) const {
    for (const Key& key : keys)
      if (key.name == name) return &key;
    return nullptr;
  }
  // The defaults, for the Settings structs' member initialisers. At compile
  // time: a name not in the table, or of another type, is a build error (the
  // throw in a constant evaluation). `at` is constexpr, called only from the
  // consteval readers below: clang 14 refuses a consteval member called
  // through `this` from a consteval member template.
  constexpr const Key& at(std::string_view name, KeyType type) const {
    const Key* key = find(name);
    if (key == nullptr) throw "no such key in the schema";
    if (key->type != type && !(type == KeyType::kString && key->type == KeyType::kPath))
      throw "the key is of another type";
    return *key;
  }
  consteval bool flag(std::string_view name) const { return at(name, KeyType::kBool).number != 0; }
  consteval int integer(std::string_view name) const {
    return static_cast<int>(at(name, KeyType::kInt).number);
  }
  consteval double number(std::string_view name) const { return at(name, KeyType::kNumber).number; }
  consteval std::string_view text(std::string_view name) const {
    return at(name, KeyType::kString).text;
  }
  consteval std::string_view choice(std::string_view name) const {
    return at(name, KeyType::kEnum).text;
  }
  template <std::size_t n>
  consteval std::array<double, n> list(std::string_view name) const {
    const Key& key = at(name, KeyType::kNumbers);
    if (key.list_size != n) throw "the list default has another length";
    std::array<double, n> out{};
    for (std::size_t i = 0; i < n; ++i) out[i] = key.list[i];
    return out;
  }
};

// A schema where a program reads it: `prefix` is the dotted path of its keys
// ("control.tpc"; "missions.*" for a section of user-chosen names).
struct Mount {
  std::string prefix;
  const Schema* schema;
};

// The default of a key as YAML (as Config::defaults_asked records it).
YAML::Node default_node(const Key& key);

// An enum's choices.
std::vector<std::string_view> choices_of(const Key& key);

// Reads a component's keys from a config, through its schema: the default and
// the range are the table's, the messages Config's getters give.
class SchemaReader {
 public:
  SchemaReader(const Config& config, const Schema& schema, std::string prefix);

  bool flag(std::string_view name) const;
  int integer(std::string_view name) const;
  double number(std::string_view name) const;
  // A range narrower than the table's, known only at run time (a limit that
  // depends on another key): the table's range is the outer one.
  double number(std::string_view name, double min, double max) const;
  int integer(std::string_view name, int min, int max) const;
  // A default that depends on another key (the table's is the usual one, as
  // the docs say): the range is the table's.
  double number_defaulting(std::string_view name, double default_value) const;
  std::vector<double> numbers(std::string_view name) const;
  template <std::size_t n>
  std::array<double, n> list(std::string_view name) const {
    const auto values = numbers(name);  // as long as the default: n, or a defect
    if (values.size() != n)
      throw std::logic_error("config schema: " + key(name) + " is no list of " + std::to_string(n));
    std::array<double, n> out{};
    std::copy(values.begin(), values.end(), out.begin());
    return out;
  }
  std::string text(std::string_view name) const;
  std::string path(std::string_view name) const;
  std::string choice(std::string_view name) const;

  // The full dotted key of `name` (for a ConfigError of a check of its own).
  std::string key(std::string_view name) const;
  const Config& config() const { return config_; }

 private:
  // Throws std::logic_error (a defect, not a config error) if the table has no
  // such key of that type.
  const Key& entry(std::string_view name, KeyType type) const;

  const Config& config_;
  const Schema& schema_;
  std::string prefix_;
};

}  // namespace quadtrack::config
