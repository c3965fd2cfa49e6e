#pragma once
// Semantic forecast quality (beyond the paper, which scores eOGMs only): how well a
// model's semantic module predicts the future SMGMs that ours feeds into R0 (PAPER.md
// "Method"), against semantic persistence (the last observed SMGM held for every step).
// Scored on the cells the ground truth observes (SMGM id != 0, the usual ignore index);
// a prediction of id 0 there is a miss. Ground truth is the dataset's SMGM, remapped to the
// model's label variant (in a noisy-label dataset that is the noisy SMGM the module was
// trained to predict).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/grid_spec.hpp"
#include "core/labels.hpp"

namespace ogm::eval {

/// Accuracy and IoU of one predictor's labels, per predicted step and over all steps.
struct SemanticScores {
  std::vector<double> accuracy;  ///< per step: correct / observed cells; -1 when no cell was observed
  std::vector<double> miou;      ///< per step: mean IoU over the classes 1..K-1 that occur (gt or pred)
  /// [class][step] IoU = TP / (TP + FP + FN); -1 when the class occurs in neither.
  std::vector<std::vector<double>> iou;
  double accuracy_all = -1, miou_all = -1;
  std::vector<double> iou_all;  ///< [class] over all steps
};

struct SemanticSummary {
  std::string variant;  ///< core::variantName of the label variant
  int classes = 0;      ///< K (id 0 included)
  int steps = 0;
  std::size_t samples = 0;
  std::vector<std::string> class_names;  ///< [K]
  SemanticScores model;                  ///< the model's argmax labels
  SemanticScores persistence;            ///< the last observed SMGM, held
  /// "What" without "where": the same observed cells, the model's argmax over the classes
  /// 1..K-1 (it may not answer "unobserved"), against the latest observed SMGM held (per
  /// cell the most recent of the observed frames that saw it). Present when every sample
  /// was added with both.
  bool has_observed_only = false;
  SemanticScores model_observed;      ///< argmax over the observed classes
  SemanticScores persistence_latest;  ///< the latest observation of each cell, held
};

/// Argmax over the class planes first_class..K-1 of predicted probabilities [steps, K, H, W]
/// -> [steps, H, W] (ties go to the lower id; first_class 1 leaves out "unobserved").
std::vector<std::uint8_t> argmaxLabels(const float* probs, int steps, int classes, std::size_t cells,
                                       int first_class = 0);

/// Accumulates per-step K x K confusion matrices sample by sample; accumulators of
/// disjoint sample sets can be merged (one per thread).
class SemanticAccumulator {
 public:
  /// Throws core::Error for an invalid spec or steps < 1.
  SemanticAccumulator(const core::GridSpec& spec, int steps, core::LabelVariant variant);

  /// One sample. `gt_smgm`: [steps, H, W] dataset SMGM ids (12-class) of the predicted
  /// frames; `last_observed`: [H, W] dataset ids of the last observed frame (the
  /// persistence forecast); `pred`: [steps, H, W] the model's ids in the variant's space.
  /// `pred_observed` ([steps, H, W], argmaxLabels with first_class 1) and `latest_observed`
  /// ([H, W] dataset ids, latestObservedLabels) add the observed-class scores; give both or
  /// neither. Throws core::Error for a null array or a predicted id >= K.
  void add(const std::uint8_t* gt_smgm, const std::uint8_t* last_observed, const std::uint8_t* pred,
           const std::uint8_t* pred_observed = nullptr, const std::uint8_t* latest_observed = nullptr);
  /// Throws core::Error if spec, steps or variant differ.
  void merge(const SemanticAccumulator& other);
  SemanticSummary summary() const;

  std::size_t samples() const { return samples_; }

 private:
  core::GridSpec spec_;
  int steps_, k_;
  core::LabelVariant variant_;
  std::array<std::uint8_t, 256> table_;  // dataset id -> the variant's id
  std::size_t samples_ = 0, samples_observed_ = 0;
  // [step][gt * K + pred] cell counts: the model, persistence, the model over the observed
  // classes, the latest observation held
  std::vector<std::vector<std::uint64_t>> conf_, conf_persist_, conf_observed_, conf_latest_;
};

}  // namespace ogm::eval
