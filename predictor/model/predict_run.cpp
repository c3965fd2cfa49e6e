#include "predictor/model/predict_run.hpp"

#include <algorithm>
#include <chrono>

#include "core/error.hpp"
#include "io/dataset.hpp"
#include "io/hash.hpp"
#include "io/predictions.hpp"
#include "predictor/model/persist.hpp"
#include "predictor/model/version.hpp"

namespace ogm::model {

PredictResult predictSplit(const PredictOptions& o) {
  setThreads(o.threads);
  const io::Split split = io::splitFromName(o.split);
  const SemanticInput sem_in = semanticInputFromName(o.semantic_input);
  LoadedModel lm = loadModel(o.model, std::nullopt, o.device);
  Model& m = lm.model;
  if (!m.hasOccupancy())
    throw core::Error(o.model.string() + ": a 'semantic' model predicts no eOGMs; use an 'ours' checkpoint");
  if (sem_in != SemanticInput::kModel && m.type() != ModelType::kOurs)
    throw core::Error(o.model.string() + ": semantic input '" + o.semantic_input +
                      "' applies to 'ours' checkpoints only; this one is '" + modelTypeName(m.type()) + "'");
  io::DatasetReader reader(o.data);
  const std::string data_name = o.data.string();
  checkCompatible(m, lm.meta, reader.attributes(), o.model.string(), data_name);
  std::size_t n = reader.size(split);
  if (n == 0) throw core::Error(data_name + ": split '" + o.split + "' is missing or empty");
  if (o.max_samples > 0) n = std::min(n, o.max_samples);

  io::PredictionInfo info;
  info.source_data_hash = io::datasetContentHash(o.data);
  info.split = o.split;
  info.checkpoint_hash = io::sha256File(o.model);
  info.model_type = modelTypeName(m.type());
  info.label_variant = m.config().label_variant;
  info.num_classes = m.forecastsSemantics() ? m.numClasses() : 0;
  info.observed_frames = m.config().extrap_start;
  info.predicted_frames = m.config().predicted();
  info.grid = reader.attributes().grid;
  nlohmann::json prov = o.provenance;
  if (sem_in != SemanticInput::kModel) prov["semantic_input"] = o.semantic_input;
  info.provenance_json = prov.dump();
  io::PredictionWriter w(o.out, info);

  const unsigned fields = datasetFields(m, false);
  const double res = reader.attributes().grid.resolution;
  PredictResult r;
  double total_ms = 0;
  for (std::size_t i = 0; i < n; ++i) {
    Batch b = toModelBatch(reader.read(split, i, 1, fields), m, o.split, {i}, data_name, res);
    const auto t0 = std::chrono::steady_clock::now();
    const Forecast f = m.predict(b, sem_in);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    total_ms += ms;
    w.append(f.eogm.data(), f.smgm.empty() ? nullptr : f.smgm.data(), static_cast<float>(ms));
    if (o.progress) o.progress(i + 1, n);
  }
  w.commit();
  r.samples = n;
  r.mean_latency_ms = total_ms / static_cast<double>(n);
  return r;
}

}  // namespace ogm::model
