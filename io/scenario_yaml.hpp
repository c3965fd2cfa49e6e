#pragma once
// Scenario files: YAML (schema in docs/SCENARIOS.md) or a user's .sumocfg, into
// core::ScenarioConfig; and the resolved configuration as JSON for provenance.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "core/config/scenario.hpp"

namespace ogm::io {

/// Load a scenario: a `.sumocfg` becomes a ScenarioConfig with `sumocfg` set, anything else
/// is parsed as scenario YAML. Relative paths are resolved against the file's folder.
/// Throws core::Error "FILE:LINE: ..." naming the key for unknown keys, bad values and
/// missing referenced files.
core::ScenarioConfig loadScenario(const std::filesystem::path& file);

/// Parse the sensor and grid settings a scenario names (presets or YAML files), so that
/// `ogmsim validate` finds a bad referenced file without running the scenario. Throws
/// core::Error "SCENARIO: key 'grid' = 'REF': " + the settings loader's message.
void checkScenarioSettings(const core::ScenarioConfig& cfg);

/// Parse scenario YAML (strict keys).
core::ScenarioConfig loadScenarioYaml(const std::filesystem::path& file);

/// A user's SUMO configuration as a scenario: warm-up 0, ego auto, everything else from
/// the file itself. Throws core::Error if the file is missing or is not a SUMO configuration.
core::ScenarioConfig scenarioFromSumocfg(const std::filesystem::path& file);

/// The step length a .sumocfg sets (`<step-length value=.../>`), if any.
std::optional<double> sumocfgStepLength(const std::filesystem::path& file);

/// Fully resolved configuration (every field, defaults included) as JSON.
nlohmann::json scenarioToJson(const core::ScenarioConfig& cfg);

std::string_view demandClassName(core::DemandClass c);  ///< "car", "truck", ..., "pedestrian"
/// Inverse of demandClassName; std::nullopt for an unknown name.
std::optional<core::DemandClass> demandClassFromName(std::string_view name);
std::string_view networkKindName(core::NetworkKind k);  ///< "grid", "spider", "random", "plain", "file"

}  // namespace ogm::io
