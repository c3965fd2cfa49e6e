#pragma once
// YAML helpers shared by every configuration parser: strict keys (an unknown key is
// an error naming the key, file and line) and typed reads with clear messages.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <initializer_list>
#include <string>

#include "core/error.hpp"

namespace ogm::io {

/// Parse a YAML file; throws core::Error "FILE:LINE: ..." on syntax errors or a missing file.
YAML::Node loadYamlFile(const std::filesystem::path& file);

/// "file:line" of a node (line 1-based), for messages.
std::string where(const std::filesystem::path& file, const YAML::Node& node);

/// Throws core::Error if `map` has a key not in `allowed` ("FILE:LINE: unknown key 'k' in
/// 'context' (allowed: a, b, c)"). A null node passes; a non-map node is an error.
void checkKeys(const std::filesystem::path& file, const YAML::Node& map, const std::string& context,
               std::initializer_list<const char*> allowed);

/// Read `map[key]` as T into `out` if present; a conversion failure throws core::Error
/// naming file, line and key. Returns whether the key was present.
template <typename T>
bool read(const std::filesystem::path& file, const YAML::Node& map, const char* key, T& out) {
  const YAML::Node n = map[key];
  if (!n.IsDefined() || n.IsNull()) return false;
  try {
    out = n.as<T>();
  } catch (const YAML::Exception&) {
    throw core::Error(where(file, n) + ": key '" + key + "' has an invalid value '" +
                      (n.IsScalar() ? n.Scalar() : std::string("<non-scalar>")) + "'");
  }
  return true;
}

}  // namespace ogm::io
