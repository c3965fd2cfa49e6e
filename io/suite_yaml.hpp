#pragma once
// Regression suite files (scenarios/suites/*.yaml; schema in docs/REGRESSION.md) into
// core::SuiteConfig. Strict keys. Errors inside one case do not stop the others: they
// are stored in CaseConfig::error so that case fails with its message.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "core/config/suite.hpp"

namespace ogm::io {

/// Load a suite. Relative paths resolve against the file's folder; model paths expand
/// "${VAR}" and "${VAR:-default}" from the environment. Throws core::Error "FILE:LINE: ..."
/// when the file is missing, not YAML, not a mapping with a non-empty `cases` list, or
/// has duplicate case names; a malformed case gets CaseConfig::error instead.
core::SuiteConfig loadSuite(const std::filesystem::path& file);

/// True when `file` parses as YAML with a top-level `cases` key (a suite, not a scenario).
bool isSuiteFile(const std::filesystem::path& file);

/// Parse "NAME" or "NAME=VALUE" (also used by --inject-fault); throws core::Error for an
/// unknown fault or a bad value, listing the known faults.
core::FaultConfig parseFault(const std::string& spec);
/// "mount_height=0.5" etc.
std::string faultToString(const core::FaultConfig& f);
const std::vector<std::string>& faultNames();

std::string_view checkTypeName(core::CheckType t);
/// Inverse of checkTypeName; std::nullopt-like: throws core::Error naming the value.
core::CheckType checkTypeFromName(std::string_view name);

/// A check's default name: "metric.mse", "persistence.car.1.0s", "cells.road", ...
std::string defaultCheckName(const core::CheckConfig& c);

/// Expand ${VAR} / ${VAR:-default} from the environment (unset and no default: "").
std::string expandEnv(const std::string& s);

/// The resolved configuration as JSON (for provenance and the report).
nlohmann::json suiteToJson(const core::SuiteConfig& s);
nlohmann::json caseToJson(const core::CaseConfig& c);

}  // namespace ogm::io
