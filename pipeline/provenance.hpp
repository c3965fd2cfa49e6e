#pragma once
// What every output records about the program that made it (DESIGN.md).
#include <nlohmann/json.hpp>
#include <string>

namespace ogm::pipeline {

/// {"ogmsim": version, "git": hash, "sumo", "embree", "mesa", "libtorch"}; versions
/// are queried once and cached (Mesa needs a tiny OSMesa context).
const nlohmann::json& provenance();
/// Multi-line human-readable form of provenance(), for `ogmsim --version`.
std::string versionText();

}  // namespace ogm::pipeline
