#pragma once
// `ogmsim predict`: run a checkpoint over every sample of one split, one sample at a
// time (so latency_ms is a per-sample figure), streaming into an io/predictions file.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace ogm::model {

struct PredictOptions {
  std::filesystem::path model;  ///< checkpoint
  std::filesystem::path data;   ///< dataset file
  std::filesystem::path out;    ///< prediction file (written atomically)
  std::string split = "test";
  std::size_t max_samples = 0;  ///< predict only the first N samples of the split (0 = all)
  std::string device = "cpu";
  int threads = 0;  ///< <= 0 = all cores
  /// ours only: what enters R_0 instead of the semantic module's forecast (model.hpp,
  /// SemanticInput): "model" (the paper's model), "persistence" or "oracle".
  std::string semantic_input = "model";
  nlohmann::json provenance = nlohmann::json::object();
  std::function<void(std::size_t done, std::size_t total)> progress;
};

struct PredictResult {
  std::size_t samples = 0;
  double mean_latency_ms = 0;
};

/// Throws core::Error (missing/empty split, checkpoint that does not fit the data,
/// NaNs with the sample index) before the output appears; the output is complete or absent.
PredictResult predictSplit(const PredictOptions& o);

}  // namespace ogm::model
