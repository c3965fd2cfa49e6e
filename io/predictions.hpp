#pragma once
// Prediction files (`ogmsim predict`; read by `ogmsim evaluate`): one HDF5 file per
// model and split, sample i being sample i of that split (DESIGN.md):
//   pred_eogm   float32 [N, P, 2, H, W]  predicted m(O), m(E) of frames extrap_start..frames-1
//   pred_smgm   float32 [N, P, K, H, W]  predicted class probabilities (models that have them)
//   latency_ms  float32 [N]              wall time of one sample's prediction
// Root attributes: format ("ogmsim-predictions/1"), source_data_hash, split,
// checkpoint_hash, model_type, label_variant, num_classes, observed_frames,
// grid_rows, grid_cols, grid_resolution, provenance (JSON). h5py:
//   f = h5py.File("pred.h5"); p = f["pred_eogm"][i]; f.attrs["split"]
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/grid_spec.hpp"

namespace ogm::io {

struct PredictionInfo {
  std::string source_data_hash;  ///< content hash of the dataset file predicted from
  std::string split;             ///< "train" | "val" | "test"
  std::string checkpoint_hash;   ///< content hash of the checkpoint (or a name for non-learned baselines)
  std::string model_type;        ///< "ours" | "prednet" | "double-prong" | "semantic" | ...
  std::string label_variant = "full";
  int num_classes = 0;        ///< K of pred_smgm; 0 = no pred_smgm
  int observed_frames = 5;    ///< frames the prediction started from
  int predicted_frames = 15;  ///< P
  core::GridSpec grid;
  std::string provenance_json = "{}";
};

/// Streams one sample at a time into a temporary file; commit() renames it into place.
/// Without commit() (an exception, an abort) nothing appears at the target.
class PredictionWriter {
 public:
  /// Throws core::Error if the output folder is missing or unwritable.
  PredictionWriter(const std::filesystem::path& file, const PredictionInfo& info);
  ~PredictionWriter();
  PredictionWriter(const PredictionWriter&) = delete;
  PredictionWriter& operator=(const PredictionWriter&) = delete;
  /// eogm: P*2*H*W floats; smgm: P*K*H*W floats (nullptr iff num_classes == 0).
  void append(const float* eogm, const float* smgm, float latency_ms);
  std::size_t size() const;
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class PredictionReader {
 public:
  /// Throws core::Error naming the file for a missing/corrupt file or missing datasets.
  explicit PredictionReader(const std::filesystem::path& file);
  ~PredictionReader();
  PredictionReader(const PredictionReader&) = delete;
  PredictionReader& operator=(const PredictionReader&) = delete;
  const PredictionInfo& info() const;
  std::size_t size() const;                      ///< N
  std::vector<float> eogm(std::size_t i) const;  ///< [P, 2, H, W]
  std::vector<float> smgm(std::size_t i) const;  ///< [P, K, H, W]; throws when the file has none
  std::vector<float> latencyMs() const;          ///< [N]

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ogm::io
