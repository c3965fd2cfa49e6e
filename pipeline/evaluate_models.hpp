#pragma once
// `ogmsim evaluate` with checkpoints: each --model predicts the split
// (model::predictSplit) into temporary prediction files beside the report folder, once
// per semantic input for `ours` checkpoints, and eval::evaluateRun scores them with the
// prediction files and baselines it is given. The temporary files are removed afterwards.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "eval/evaluate_run.hpp"

namespace ogm::pipeline {

/// One prediction run of `evaluate`: a checkpoint with one semantic input.
struct ModelRun {
  std::filesystem::path checkpoint;
  std::string semantic_input;  ///< "model", "persistence" or "oracle" (model::SemanticInput)
  std::string name;            ///< report row: the checkpoint's stem, "-INPUT-semantics" unless "model"
  std::string source;          ///< shown in the report: the path, plus the semantic input unless "model"
};

/// The runs for `models` (checkpoint, its model_type) and `semantic_inputs`: every checkpoint
/// with "model", `ours` checkpoints also with each other input, in the order given. Throws
/// core::Error for an empty or unknown input list, or an input other than "model" that no
/// `ours` checkpoint takes.
std::vector<ModelRun> planModelRuns(const std::vector<std::pair<std::filesystem::path, std::string>>& models,
                                    const std::vector<std::string>& semantic_inputs);

struct EvaluateModelsOptions {
  eval::EvaluateOptions eval;                 ///< data, split, out, --pred files, baselines, config
  std::vector<std::filesystem::path> models;  ///< checkpoints to predict with and score
  std::vector<std::string> semantic_inputs = {"model"};
  std::string device = "cpu";  ///< inference device: "cpu" or "cuda"
  /// Inference progress per checkpoint: (checkpoint file name, samples done, total).
  std::function<void(const std::string& checkpoint, std::size_t done, std::size_t total)> predict_progress;
};

/// Checks the report folder's parent and the run plan before any inference, predicts, then
/// eval::evaluateRun. Throws core::Error naming the file or option.
eval::EvaluateResult evaluateModels(EvaluateModelsOptions o);

}  // namespace ogm::pipeline
