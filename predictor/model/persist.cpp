#include "predictor/model/persist.hpp"

#include <cmath>

#include "core/error.hpp"
#include "core/labels.hpp"
#include "io/model_yaml.hpp"

namespace ogm::model {

nlohmann::json makeHeader(const Model& m, const CheckpointMeta& meta) {
  nlohmann::json h;
  h["model_type"] = modelTypeName(m.type());
  h["config"] = io::toJson(m.config());
  h["label_variant"] = m.config().label_variant;
  h["num_classes"] = m.numClasses();
  h["source_classes"] = core::kNumSmgmClasses;
  h["grid"] = {{"rows", meta.grid.rows}, {"cols", meta.grid.cols}, {"resolution", meta.grid.resolution}};
  h["train_data_hash"] = meta.train_data_hash;
  h["train_data_file"] = meta.train_data_file;
  h["provenance"] = meta.provenance;
  h["training"] = meta.training;
  return h;
}

void saveModel(const std::filesystem::path& file, const Model& m, const CheckpointMeta& meta, bool with_optimizer,
               const nlohmann::json& extra_header) {
  io::Checkpoint c;
  c.header = makeHeader(m, meta);
  if (extra_header.is_object())
    for (auto it = extra_header.begin(); it != extra_header.end(); ++it) c.header[it.key()] = it.value();
  c.params = m.parameters();
  if (with_optimizer) c.optimizer = m.optimizerState();
  io::writeCheckpoint(file, c, with_optimizer);
}

LoadedModel loadModel(const std::filesystem::path& file, std::optional<ModelType> expected, const std::string& device,
                      bool with_optimizer) {
  io::Checkpoint c = io::readCheckpoint(file, with_optimizer);
  const auto& h = c.header;
  try {
    const ModelType type = modelTypeFromName(h.at("model_type").get<std::string>());
    if (expected && *expected != type)
      throw core::Error("checkpoint holds a '" + modelTypeName(type) + "' model, expected '" +
                        modelTypeName(*expected) + "'");
    const core::ModelConfig cfg = io::modelConfigFromJson(h.at("config"));
    const int K = h.at("num_classes").get<int>();
    const int K_cfg = core::numClasses(core::variantFromName(cfg.label_variant));
    Model m(type, cfg, (type == ModelType::kSemantic || type == ModelType::kOurs) ? K : K_cfg, device);
    m.loadParameters(c.params);
    if (with_optimizer && !c.optimizer.empty()) m.loadOptimizerState(c.optimizer);
    CheckpointMeta meta;
    const auto& g = h.at("grid");
    meta.grid.rows = g.at("rows").get<int>();
    meta.grid.cols = g.at("cols").get<int>();
    meta.grid.resolution = g.at("resolution").get<double>();
    meta.train_data_hash = h.value("train_data_hash", "");
    meta.train_data_file = h.value("train_data_file", "");
    meta.provenance = h.value("provenance", nlohmann::json::object());
    meta.training = h.value("training", nlohmann::json::object());
    return {std::move(m), h, meta};
  } catch (const nlohmann::json::exception& e) {
    throw core::Error(file.string() + ": checkpoint header lacks a field or has a bad one (" + e.what() + ")");
  } catch (const core::Error& e) {
    throw core::Error(file.string() + ": " + e.what());
  }
}

int datasetClassCount(const io::DatasetAttributes& attrs) {
  const std::string lm = attrs.label_map.empty() ? io::defaultLabelMapJson() : attrs.label_map;
  try {
    const auto j = nlohmann::json::parse(lm);
    if (j.contains("smgm_classes")) return static_cast<int>(j.at("smgm_classes").size());
  } catch (const nlohmann::json::exception&) {
  }
  return core::kNumSmgmClasses;
}

void checkCompatible(const Model& m, const CheckpointMeta& meta, const io::DatasetAttributes& a,
                     const std::string& ckpt, const std::string& data) {
  if (a.grid.rows != meta.grid.rows || a.grid.cols != meta.grid.cols || a.grid.resolution != meta.grid.resolution)
    throw core::Error("checkpoint " + ckpt + " was trained on " + meta.grid.str() + " grids, dataset " + data +
                      " has " + a.grid.str() + " (grid size differs)");
  const int dk = datasetClassCount(a);
  if (m.hasSemantics() && dk != core::kNumSmgmClasses)
    throw core::Error("dataset " + data + " declares " + std::to_string(dk) + " SMGM classes, checkpoint " + ckpt +
                      " expects " + std::to_string(core::kNumSmgmClasses) + " (class count differs)");
  if (a.sequence_length < m.config().extrap_start)
    throw core::Error("dataset " + data + " has " + std::to_string(a.sequence_length) +
                      "-frame sequences, the model needs >= " + std::to_string(m.config().extrap_start));
  m.checkGrid(a.grid.rows, a.grid.cols);
}

unsigned datasetFields(const Model& m, bool training) {
  unsigned f = 0;
  if (m.hasOccupancy()) f |= io::kFieldEogm;
  if (m.hasSemantics()) f |= io::kFieldSmgm;
  if (m.needsMask() || (training && m.isMotion())) f |= io::kFieldDynamicMask;
  if (m.isMotion()) f |= io::kFieldEgoPose;
  return f;
}

Batch toModelBatch(io::SampleBatch&& s, const Model& m, const std::string& split, const std::vector<std::size_t>& idx,
                   const std::string& data, double resolution) {
  Batch b;
  b.resolution = resolution;
  b.n = static_cast<int>(s.count);
  b.frames = s.frames;
  b.rows = s.rows;
  b.cols = s.cols;
  const std::size_t per = static_cast<std::size_t>(s.frames) * s.cells();
  auto where = [&](std::size_t row) {
    return data + ": split '" + split + "' sample " + std::to_string(row < idx.size() ? idx[row] : row);
  };
  if (m.hasOccupancy()) {
    if (s.count > 0 && s.eogm.size() != s.count * per * 2)
      throw core::Error(data + ": split '" + split + "' eogm holds " +
                        std::to_string(s.eogm.size() / std::max<std::size_t>(1, s.count * per)) +
                        " channels per cell, expected 2 (m(O), m(E)) (wrong channel count)");
    for (std::size_t i = 0; i < s.eogm.size(); ++i) {
      if (!std::isfinite(s.eogm[i])) {
        const std::size_t row = i / (per * 2);
        const std::size_t frame = (i % (per * 2)) / (2 * s.cells());
        throw core::Error(where(row) + " frame " + std::to_string(frame) + " has a non-finite eOGM mass (" +
                          std::to_string(s.eogm[i]) + ")");
      }
    }
    b.eogm = std::move(s.eogm);
  }
  if (m.hasSemantics()) {
    if (s.smgm.size() != s.count * per)
      throw core::Error(data + ": split '" + split + "' smgm has the wrong size (expected [N, frames, H, W])");
    const auto table = core::remapTable(core::variantFromName(m.config().label_variant));
    for (std::size_t i = 0; i < s.smgm.size(); ++i) {
      if (s.smgm[i] >= core::kNumSmgmClasses)
        throw core::Error(where(i / per) + " has SMGM id " + std::to_string(s.smgm[i]) +
                          " >= " + std::to_string(core::kNumSmgmClasses) + " classes (class count differs)");
      s.smgm[i] = table[s.smgm[i]];
    }
    b.smgm = std::move(s.smgm);
  }
  if (m.needsMask() || (m.isMotion() && !s.dynamic_mask.empty())) {
    if (s.dynamic_mask.size() != s.count * per)
      throw core::Error(data + ": split '" + split + "' dynamic_mask has the wrong size");
    b.mask = std::move(s.dynamic_mask);
  }
  if (m.isMotion()) {
    if (s.ego_pose.size() != s.count * static_cast<std::size_t>(s.frames) * 3)
      throw core::Error(data + ": split '" + split + "' ego_pose has the wrong size (expected [N, frames, 3])");
    for (std::size_t i = 0; i < s.ego_pose.size(); ++i)
      if (!std::isfinite(s.ego_pose[i]))
        throw core::Error(where(i / (static_cast<std::size_t>(s.frames) * 3)) + " frame " +
                          std::to_string((i / 3) % static_cast<std::size_t>(s.frames)) + " has a non-finite ego pose");
    b.ego_pose = std::move(s.ego_pose);
  }
  return b;
}

}  // namespace ogm::model
