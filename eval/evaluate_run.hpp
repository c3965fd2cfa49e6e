#pragma once
// `ogmsim evaluate` minus model inference: scores prediction files and the non-learned
// baselines against one split of a dataset and writes the report. Learned models come
// in as prediction files (pipeline/evaluate_models.hpp predicts each --model first), so eval/
// needs no LibTorch.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config/eval.hpp"
#include "eval/report.hpp"

namespace ogm::eval {

/// A prediction file to score (io/predictions.hpp layout: pred_eogm [N, P, 2, H, W]).
struct PredictionSource {
  std::filesystem::path file;
  std::string name;           ///< "" = the file's stem (made unique)
  std::string kind = "pred";  ///< "model" for files made from a --model checkpoint
  std::string source;         ///< shown in the report; "" = the file path
  double latency_ms = -1;     ///< < 0: the file's own latency_ms mean
};

struct EvaluateOptions {
  std::filesystem::path data;  ///< dataset file
  std::string split = "test";
  std::vector<PredictionSource> predictions;
  /// Non-learned references (baselineNames(), all by default): "persistence",
  /// "constant_velocity", "ego_motion_persistence" and "oracle_motion" (kind "oracle":
  /// it reads the true future poses and boxes).
  std::vector<std::string> baselines = {"persistence", "constant_velocity", "ego_motion_persistence", "oracle_motion"};
  std::filesystem::path out;  ///< report folder (written atomically)
  core::EvalConfig config;
  std::size_t max_samples = 0;  ///< 0 = the whole split
  int threads = 2;              ///< metric threads (results depend only on this number)
  nlohmann::json provenance = nlohmann::json::object();
  std::function<void(std::size_t done, std::size_t total)> progress;
};

struct EvaluateResult {
  std::size_t samples = 0;
  std::vector<ModelResult> models;
  ReportOutput report;
};

/// Names accepted by --baselines.
const std::vector<std::string>& baselineNames();

/// The checks of the input that need no scoring: the split exists and is not empty, the
/// sequences leave frames to predict, every named qualitative sample is among the samples
/// scored. Returns the number of samples scored. Throws core::Error. Callers that predict
/// before scoring (pipeline::evaluateModels) call it first, so bad input fails at once.
std::size_t checkEvaluateInput(const EvaluateOptions& o);

/// Throws core::Error before writing anything for: a missing or empty split, a
/// prediction file whose grid, frame counts, split or sample count do not match the
/// data, an unknown baseline, nothing to score, an unwritable output folder.
EvaluateResult evaluateRun(const EvaluateOptions& o);

}  // namespace ogm::eval
