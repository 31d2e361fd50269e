// Private helpers for reading YAML with errors that name the file, the line and the key.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <string>

#include "zenith/io/error.hpp"

namespace zenith::yaml {

inline std::string Where(const std::string& source, const YAML::Node& node) {
  const auto mark = node.Mark();
  if (mark.line < 0) return source;
  return source + ":" + std::to_string(mark.line + 1);
}

[[noreturn]] inline void Fail(const std::string& source, const YAML::Node& node,
                              const std::string& key, const std::string& expected) {
  throw InputError(Where(source, node) + ": key '" + key + "': expected " + expected);
}

inline YAML::Node Required(const std::string& source, const YAML::Node& parent,
                           const std::string& key) {
  if (!parent.IsMap()) Fail(source, parent, key, "a mapping that holds it");
  YAML::Node child = parent[key];
  if (!child) {
    throw InputError(Where(source, parent) + ": missing key '" + key + "'");
  }
  return child;
}

// The name of a mapping's key; throws InputError for a key that is a list or a mapping.
inline std::string KeyName(const std::string& source, const YAML::Node& key) {
  if (!key.IsScalar()) throw InputError(Where(source, key) + ": a key must be a name");
  return key.Scalar();
}

inline double ToDouble(const std::string& source, const YAML::Node& node, const std::string& key) {
  double value = 0.0;
  if (!node.IsScalar() || !YAML::convert<double>::decode(node, value) || !std::isfinite(value)) {
    Fail(source, node, key, "a finite number");
  }
  return value;
}

inline long long ToInteger(const std::string& source, const YAML::Node& node,
                           const std::string& key) {
  long long value = 0;
  if (!node.IsScalar() || !YAML::convert<long long>::decode(node, value)) {
    Fail(source, node, key, "an integer");
  }
  return value;
}

inline bool ToBool(const std::string& source, const YAML::Node& node, const std::string& key) {
  bool value = false;
  if (!node.IsScalar() || !YAML::convert<bool>::decode(node, value)) {
    Fail(source, node, key, "true or false");
  }
  return value;
}

inline std::string ToString(const std::string& source, const YAML::Node& node,
                            const std::string& key) {
  if (!node.IsScalar()) Fail(source, node, key, "a string");
  return node.Scalar();
}

inline double RequiredDouble(const std::string& source, const YAML::Node& parent,
                             const std::string& key) {
  return ToDouble(source, Required(source, parent, key), key);
}

inline double OptionalDouble(const std::string& source, const YAML::Node& parent,
                             const std::string& key, double fallback) {
  const YAML::Node child = parent[key];
  return child ? ToDouble(source, child, key) : fallback;
}

// Parses text, turning yaml-cpp's syntax errors into InputError naming the source.
inline YAML::Node Parse(const std::string& source, const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML (" + e.msg +
                     ")");
  }
}

}  // namespace zenith::yaml
