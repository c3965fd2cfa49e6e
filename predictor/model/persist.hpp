#pragma once
// Saving and loading models as io::Checkpoint files, and the checks that a checkpoint
// fits a dataset (grid size, class count, pooling divisibility, model type).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/grid_spec.hpp"
#include "io/dataset.hpp"
#include "predictor/model/model.hpp"

namespace ogm::model {

/// What a checkpoint header records besides the weights (io/checkpoint.hpp).
struct CheckpointMeta {
  core::GridSpec grid;
  std::string train_data_hash;  ///< io::datasetContentHash of the training file
  std::string train_data_file;  ///< its path when trained (informational)
  nlohmann::json provenance = nlohmann::json::object();
  nlohmann::json training = nlohmann::json::object();  ///< stage, epoch, val loss, semantic source...
};

/// Header JSON of a model: model_type, config, label_variant, num_classes, grid,
/// train_data_hash, train_data_file, provenance, training.
nlohmann::json makeHeader(const Model& m, const CheckpointMeta& meta);

/// Write `m` (weights, optimizer state unless `with_optimizer` is false, header).
void saveModel(const std::filesystem::path& file, const Model& m, const CheckpointMeta& meta,
               bool with_optimizer = true, const nlohmann::json& extra_header = {});

struct LoadedModel {
  Model model;
  nlohmann::json header;
  CheckpointMeta meta;
};
/// Load a checkpoint; `expected` (if given) must match the stored model type, else
/// core::Error "CKPT: checkpoint holds a 'X' model, expected 'Y'". Optimizer state is
/// restored when present and `with_optimizer`.
LoadedModel loadModel(const std::filesystem::path& file, std::optional<ModelType> expected = std::nullopt,
                      const std::string& device = "cpu", bool with_optimizer = false);

/// Throws core::Error saying what differs when a model trained on `meta.grid` cannot
/// run on a dataset with `attrs` (grid size/resolution, SMGM class count, sequence
/// length, pooling divisibility).
void checkCompatible(const Model& m, const CheckpointMeta& meta, const io::DatasetAttributes& attrs,
                     const std::string& ckpt_name, const std::string& data_name);

/// Number of SMGM classes a dataset's label map declares (12 for ogmsim datasets).
int datasetClassCount(const io::DatasetAttributes& attrs);

/// The dataset fields (io::Field bits) `m` reads to predict, or to train when `training`
/// (the motion models' loss also reads the dynamic mask).
unsigned datasetFields(const Model& m, bool training);

/// Rows of a dataset batch as a model::Batch for `m`: SMGM ids remapped into the
/// label variant, the mask kept for Double-Prong and the motion models, the ego poses
/// and `resolution` [m/cell] for the motion models. Throws core::Error naming the split
/// and sample index (`first_index` + row) for NaN/inf masses or poses, a wrong channel
/// count, or SMGM ids >= the dataset's class count.
Batch toModelBatch(io::SampleBatch&& b, const Model& m, const std::string& split,
                   const std::vector<std::size_t>& indices, const std::string& data_name, double resolution);

}  // namespace ogm::model
