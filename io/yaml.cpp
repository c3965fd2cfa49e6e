#include "io/yaml.hpp"

#include <fstream>
#include <sstream>

namespace ogm::io {

YAML::Node loadYamlFile(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw core::Error(file.string() + ": cannot open file");
  try {
    return YAML::Load(in);
  } catch (const YAML::ParserException& e) {
    throw core::Error(file.string() + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  }
}

std::string where(const std::filesystem::path& file, const YAML::Node& node) {
  const auto m = node.Mark();
  if (m.line < 0) return file.string();
  return file.string() + ":" + std::to_string(m.line + 1);
}

void checkKeys(const std::filesystem::path& file, const YAML::Node& map, const std::string& context,
               std::initializer_list<const char*> allowed) {
  if (!map.IsDefined() || map.IsNull()) return;
  if (!map.IsMap()) throw core::Error(where(file, map) + ": '" + context + "' must be a mapping");
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const char* a : allowed) ok = ok || key == a;
    if (!ok) {
      std::ostringstream list;
      const char* sep = "";
      for (const char* a : allowed) {
        list << sep << a;
        sep = ", ";
      }
      throw core::Error(where(file, kv.first) + ": unknown key '" + key + "' in '" + context +
                        "' (allowed: " + list.str() + ")");
    }
  }
}

}  // namespace ogm::io
