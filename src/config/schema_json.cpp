#include "quadtrack/config/schema_json.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace quadtrack::config {
namespace {

std::string quoted(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char escape[8];
      std::snprintf(escape, sizeof escape, "\\u%04x", static_cast<unsigned>(c));
      out += escape;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

// The shortest text that reads back as the same double, always with a point or
// an exponent (a JSON reader then sees a float, as for any other number key).
std::string real(double value) {
  if (!std::isfinite(value)) return "null";  // JSON has no infinity; no table holds one
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), result.ptr);
  if (text.find_first_of(".e") == std::string::npos) text += ".0";
  return text;
}

std::string default_of(const Key& key) {
  switch (key.type) {
    case KeyType::kBool:
      return key.number != 0 ? "true" : "false";
    case KeyType::kInt:
      return std::to_string(static_cast<long long>(key.number));
    case KeyType::kNumber:
      return real(key.number);
    case KeyType::kNumbers: {
      std::string out = "[";
      for (std::size_t i = 0; i < key.list_size; ++i) out += (i ? ", " : "") + real(key.list[i]);
      return out + "]";
    }
    case KeyType::kString:
    case KeyType::kPath:
    case KeyType::kEnum:
      return quoted(key.text);
  }
  return "null";
}

}  // namespace

std::string schema_json(const std::vector<Mount>& mounts) {
  std::string out = "{\n \"keys\": [";
  bool first = true;
  for (const auto& mount : mounts) {
    for (const Key& key : mount.schema->keys) {
      out += first ? "\n  {" : ",\n  {";
      first = false;
      out += "\"key\": " + quoted(mount.prefix + "." + std::string(key.name));
      out += ", \"type\": " + quoted(to_string(key.type));
      out += ", \"default\": " + default_of(key);
      if (key.type == KeyType::kInt) {
        out += ", \"min\": " + std::to_string(static_cast<long long>(key.min));
        out += ", \"max\": " + std::to_string(static_cast<long long>(key.max));
      } else if (key.type == KeyType::kNumber || key.type == KeyType::kNumbers) {
        out += ", \"min\": " + real(key.min) + ", \"max\": " + real(key.max);
      }
      if (!key.bounds.empty()) out += ", \"bounds\": " + quoted(key.bounds);
      if (key.type == KeyType::kEnum) {
        out += ", \"choices\": [";
        bool first_choice = true;
        for (const auto choice : choices_of(key)) {
          out += (first_choice ? "" : ", ") + quoted(choice);
          first_choice = false;
        }
        out += "]";
      }
      out += ", \"unit\": " + quoted(key.unit);
      out += ", \"doc\": " + quoted(key.doc);
      out += ", \"component\": " + quoted(mount.schema->component) + "}";
    }
  }
  return out + "\n ]\n}\n";
}

}  // namespace quadtrack::config
