#pragma once
// Grid-builder settings from YAML into core::GridBuilderConfig (schema in docs/GRID.md),
// and the resolved configuration as JSON for provenance. Strict keys.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/config/grid_builder.hpp"

namespace ogm::io {

/// Parse a grid YAML file. Throws core::Error "FILE:LINE: ..." naming the key for
/// unknown keys, bad values (masses outside [0, 1], a grid extent that is not a whole
/// number of cells, ...).
core::GridBuilderConfig loadGridBuilderConfig(const std::filesystem::path& file);

/// A grid reference as scenarios hold it: "default" (or empty) = the reference
/// configuration, "per-sweep" = the same without temporal fusion, anything else a YAML
/// file. Throws core::Error for an unknown preset or a bad file.
core::GridBuilderConfig resolveGridBuilderConfig(const std::string& ref);

/// Every field, defaults included.
nlohmann::json gridBuilderToJson(const core::GridBuilderConfig& cfg);

}  // namespace ogm::io
