#include "pipeline/evaluate_models.hpp"

#include <algorithm>
#include <memory>

#include "core/error.hpp"
#include "io/atomic.hpp"
#include "io/checkpoint.hpp"
#include "pipeline/provenance.hpp"
#include "predictor/model/model.hpp"
#include "predictor/model/predict_run.hpp"

namespace ogm::pipeline {
namespace fs = std::filesystem;

std::vector<ModelRun> planModelRuns(const std::vector<std::pair<fs::path, std::string>>& models,
                                    const std::vector<std::string>& semantic_inputs) {
  if (semantic_inputs.empty()) throw core::Error("--semantic-inputs: empty list");
  for (const auto& s : semantic_inputs) model::semanticInputFromName(s);  // refuse unknown names first
  std::vector<ModelRun> runs;
  for (const auto& [ckpt, type] : models) {
    for (const auto& s : semantic_inputs) {
      // an input other than the module's own forecast replaces ours' R_0 semantics only
      if (s != "model" && type != "ours") continue;
      const bool own = s == "model";
      runs.push_back({ckpt, s, ckpt.stem().string() + (own ? "" : "-" + s + "-semantics"),
                      ckpt.string() + (own ? "" : " (semantic input: " + s + ")")});
    }
  }
  for (const auto& s : semantic_inputs)
    if (s != "model" && std::none_of(runs.begin(), runs.end(), [&](const auto& r) { return r.semantic_input == s; }))
      throw core::Error("--semantic-inputs " + s + ": no --model is an 'ours' checkpoint");
  return runs;
}

eval::EvaluateResult evaluateModels(EvaluateModelsOptions o) {
  const fs::path out(o.eval.out);
  const fs::path parent = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  io::ensureWritableDir(parent);     // fail on the output folder before any inference
  eval::checkEvaluateInput(o.eval);  // and on the split and the qualitative samples
  std::vector<std::pair<fs::path, std::string>> typed;
  for (const auto& m : o.models) typed.emplace_back(m, io::readCheckpointHeader(m).value("model_type", ""));
  const std::vector<ModelRun> runs = planModelRuns(typed, o.semantic_inputs);
  std::unique_ptr<io::AtomicPath> tmp;  // never committed: removed with everything in it
  if (!runs.empty()) {
    tmp = std::make_unique<io::AtomicPath>(parent / (out.filename().string() + ".predictions"));
    fs::create_directories(tmp->tmp());
  }
  std::vector<eval::PredictionSource> predictions;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const ModelRun& run = runs[i];
    model::PredictOptions po;
    po.model = run.checkpoint;
    po.data = o.eval.data;
    po.split = o.eval.split;
    po.max_samples = o.eval.max_samples;  // only what is scored
    po.device = o.device;
    po.threads = o.eval.threads;
    po.semantic_input = run.semantic_input;
    po.provenance = provenance();
    po.out = tmp->tmp() / (std::to_string(i) + "_" + run.name + ".h5");
    if (o.predict_progress) {
      const std::string file = run.checkpoint.filename().string();
      po.progress = [&o, file](std::size_t d, std::size_t t) { o.predict_progress(file, d, t); };
    }
    const auto r = model::predictSplit(po);
    predictions.push_back({po.out, run.name, "model", run.source, r.mean_latency_ms});
  }
  // checkpoints first, then the prediction files the caller gave (the report's row order)
  o.eval.predictions.insert(o.eval.predictions.begin(), predictions.begin(), predictions.end());
  return eval::evaluateRun(o.eval);
}

}  // namespace ogm::pipeline
