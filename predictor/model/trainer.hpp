#pragma once
// Training (PAPER.md "Training"): stage 1 next-frame prediction (error mode), stage 2
// recursive fine-tuning from stage 1's best weights; Adam, the learning rate dropping
// late; the best-validation checkpoint kept; `ours` trains its semantic module first.
// Files beside `out` (e.g. out = model.h5):
//   model.h5           best-validation checkpoint (the result)
//   model.last.h5      last finished epoch with optimizer, RNG and data-order state (--resume)
//   model.log.json     per-epoch losses, rates and learning rates
//   model.semantic.*   the same three for the semantic module of `ours`
// Library code: reports progress through a callback and never prints.
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

#include "core/config/model.hpp"
#include "predictor/model/model.hpp"

namespace ogm::model {

struct TrainProgress {
  std::string phase;       ///< "semantic" or the model type being trained
  int stage = 1;           ///< 1 or 2
  int epoch = 0;           ///< 0-based, within the stage
  int epochs = 0;          ///< of this stage
  std::size_t done = 0;    ///< sequences done this epoch
  std::size_t total = 0;   ///< sequences per epoch
  double loss = 0;         ///< running mean training loss this epoch
  double seq_per_s = 0;    ///< training throughput this epoch [sequences/s]
  bool epoch_end = false;  ///< set once per epoch, after validation
  double val_loss = 0;     ///< with epoch_end
  bool best = false;       ///< with epoch_end: this epoch is the best so far
};

struct TrainOptions {
  std::filesystem::path data;  ///< dataset file (io/dataset.hpp); uses 'train' and 'val'
  std::filesystem::path out;   ///< result checkpoint
  ModelType type = ModelType::kOurs;
  core::ModelConfig cfg;
  std::string device = "cpu";
  int threads = 0;                      ///< Torch threads; <= 0 = all cores
  bool resume = false;                  ///< continue from out's .last.h5 files
  std::filesystem::path semantic_ckpt;  ///< ours: a trained semantic checkpoint instead of training one
  /// Fine-tuning: start from this trained checkpoint's weights (same model type and sizes;
  /// ours: its semantic module too, unless semantic_ckpt is set) with a fresh optimizer,
  /// then run cfg's stages (stage1.epochs: 0 = stage 2 only). Ignored when resuming.
  std::filesystem::path init_ckpt;
  int max_epochs = -1;  ///< stop after this many epochs in this run (resume later); -1 = all
  nlohmann::json provenance = nlohmann::json::object();
  std::function<void(const TrainProgress&)> progress;
};

struct TrainResult {
  std::filesystem::path checkpoint;  ///< the result (exists once finished)
  bool finished = false;             ///< false when max_epochs stopped the run early
  double best_val_loss = 0;
  int epochs_run = 0;  ///< in this run
};

/// Sibling of `out` with the extension replaced: sibling("a/m.h5", ".last.h5") = "a/m.last.h5".
std::filesystem::path sibling(const std::filesystem::path& out, const std::string& suffix);

/// Train. Throws core::Error (bad data, config, resume state that does not match) before
/// any checkpoint is written over; every file is written atomically.
TrainResult train(const TrainOptions& opts);

}  // namespace ogm::model
