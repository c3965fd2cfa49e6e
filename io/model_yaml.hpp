#pragma once
// Model configuration files (predictor/configs/*.yaml) -> core::ModelConfig, and the
// JSON form a checkpoint's header embeds. Keys are strict: an unknown key is an error
// naming the file, line and key.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/config/model.hpp"

namespace ogm::io {

/// Parse a model YAML file. Throws core::Error "FILE:LINE: ..." for syntax errors,
/// unknown keys, bad values, and for an inconsistent architecture (see validate()).
core::ModelConfig loadModelConfig(const std::filesystem::path& file);

/// Throws core::Error naming the field when sizes disagree (filter lists vs layers,
/// non-positive sizes, even kernels, an unknown gate activation or label variant,
/// extrap_start outside [1, frames)). `where` prefixes the message.
void validateModelConfig(const core::ModelConfig& cfg, const std::string& where);

nlohmann::json toJson(const core::ModelConfig& cfg);
/// Inverse of toJson; throws core::Error naming the key for a missing or bad field.
core::ModelConfig modelConfigFromJson(const nlohmann::json& j);

}  // namespace ogm::io
