// YAML helpers of the config reference tests (test/docs): a node by dotted
// key, its text, and whether a default the code gives and one a file documents
// are the same value.
#pragma once

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <string>

namespace quadtrack::test {

// The node at a dotted key of a YAML tree (undefined if absent). reset(), not
// operator=: assigning a yaml-cpp node overwrites the node it refers to.
inline YAML::Node at(const YAML::Node& root, const std::string& key) {
  YAML::Node node;
  node.reset(root);
  std::size_t begin = 0;
  while (begin <= key.size()) {
    const std::size_t end = std::min(key.find('.', begin), key.size());
    if (!node.IsMap()) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node& current = node;  // const: a lookup never inserts
    const YAML::Node child = current[key.substr(begin, end - begin)];
    if (!child.IsDefined()) return YAML::Node(YAML::NodeType::Undefined);
    node.reset(child);
    begin = end + 1;
  }
  return node;
}

inline std::string text(const YAML::Node& node) {
  YAML::Emitter out;
  out << YAML::Flow << node;
  return out.c_str();
}

// Numbers compare as numbers (0.2 and 2e-1 are one default), the rest as text.
inline bool same_scalar(const YAML::Node& a, const YAML::Node& b) {
  double x = 0;
  double y = 0;
  if (YAML::convert<double>::decode(a, x) && YAML::convert<double>::decode(b, y))
    return std::abs(x - y) <= 1e-12 * std::max({1.0, std::abs(x), std::abs(y)});
  bool p = false;
  bool q = false;
  if (YAML::convert<bool>::decode(a, p) && YAML::convert<bool>::decode(b, q)) return p == q;
  return a.Scalar() == b.Scalar();
}

inline bool same_value(const YAML::Node& code, const YAML::Node& documented) {
  if (code.IsScalar() && documented.IsScalar()) return same_scalar(code, documented);
  if (code.IsSequence() && documented.IsSequence()) {
    if (code.size() != documented.size()) return false;
    for (std::size_t i = 0; i < code.size(); ++i)
      if (!same_value(code[i], documented[i])) return false;
    return true;
  }
  return false;
}

}  // namespace quadtrack::test
