#pragma once
// Metrics over predicted eOGMs (PAPER.md "Metrics"): MSE of p(O), image similarity
// (IS), dynamic MSE, and object persistence (beyond the paper). Inputs are plain float
// arrays in the dataset's layout, so any predictor's output can be scored.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/config/eval.hpp"
#include "core/grid_spec.hpp"
#include "core/world_state.hpp"

namespace ogm::eval {

/// p(O) = 0.5 (1 - m(E)) + 0.5 m(O) (pignistic) of `cells` cells of one eOGM frame laid
/// out [2, H, W] (m(O) plane, then m(E) plane); writes `cells` values to `out`.
void pignistic(const float* eogm, std::size_t cells, float* out);

/// Names of the IS classes 0, 1, 2.
inline constexpr std::array<const char*, 3> kIsClassNames{"occupied", "unknown", "free"};

/// Image similarity of one frame, split by class (0 occupied, 1 unknown, 2 free).
struct ImageSimilarity {
  double total = 0;                    ///< sum over classes and both directions (lower is better)
  std::array<double, 3> gt_to_pred{};  ///< d(gt -> pred, c) [cells]
  std::array<double, 3> pred_to_gt{};  ///< d(pred -> gt, c) [cells]
  /// The ground truth has class c and the prediction none: both directions of c then
  /// cost H + W, so one such frame adds 2 (H + W) to IS however close the p(O) values are.
  std::array<bool, 3> missing_in_pred{};
};

/// IS of one frame (PAPER.md, after Birk & Carpin): p(O) -> occupied (p >= 0.85),
/// unknown (0.20 <= p < 0.85), free (p < 0.20); d(A->B, c) is the mean over A's class-c
/// cells of the L1 distance in cells to B's nearest class-c cell, or H + W when A or B
/// has no class-c cell. Uses exact L1 distance transforms (two passes, 4-neighbourhood),
/// O(H W). `p_gt`, `p_pred`: rows x cols p(O) values.
ImageSimilarity imageSimilarity(const float* p_gt, const float* p_pred, int rows, int cols,
                                const core::MetricsConfig& cfg = {});
/// The same by brute force, O((H W)^2): the reference the tests check the fast one against.
ImageSimilarity imageSimilarityBruteForce(const float* p_gt, const float* p_pred, int rows, int cols,
                                          const core::MetricsConfig& cfg = {});

/// Mean and standard error (sample standard deviation / sqrt(n)) of n values.
struct Stat {
  double mean = 0;
  double sem = 0;  ///< standard error of the mean
  std::size_t n = 0;
};

/// Running sum / sum of squares; stat() gives mean and standard error.
struct Moments {
  double sum = 0, sum_sq = 0;
  std::size_t n = 0;
  void add(double v) {
    sum += v;
    sum_sq += v * v;
    ++n;
  }
  void add(const Moments& o) {
    sum += o.sum;
    sum_sq += o.sum_sq;
    n += o.n;
  }
  Stat stat() const;
};

/// A metric as mean +- standard error over test samples (each sample's value is its mean
/// over the predicted steps), overall and per predicted step.
struct Metric {
  Stat overall;
  std::vector<Stat> per_step;
};
/// MSE-like metrics also carry the cell-wise standard error the paper reports (over all
/// samples x steps x cells), overall and per step.
struct CellMetric : Metric {
  Stat cellwise;
  std::vector<Stat> per_step_cellwise;
};

/// Object persistence counts for one class and step.
struct Persistence {
  std::size_t seen = 0;  ///< moving agents the ground truth sees
  std::size_t held = 0;  ///< of those, held by the prediction
  /// held / seen, or -1 when nothing was seen.
  double rate() const { return seen ? static_cast<double>(held) / static_cast<double>(seen) : -1.0; }
  /// Binomial standard error sqrt(r (1 - r) / seen); 0 when nothing was seen.
  double semRate() const;
};

/// Occupied cells of one predicted step (beyond the paper): the ground truth's occupied
/// cells (p(O) >= the IS occupied threshold), split by its dynamic mask, how many of them
/// the prediction calls occupied too, and the prediction's m(O) there. A model that keeps
/// m(E) but lets m(O) fade shows a low recall and mean m(O) where its MSE stays close to
/// the others' (occupied cells are a few percent of a grid).
struct OccupiedCells {
  std::array<std::size_t, 2> gt{};    ///< [static, dynamic] ground-truth occupied cells
  std::array<std::size_t, 2> held{};  ///< [static, dynamic] of those, predicted occupied
  std::array<double, 2> pred_mo{};    ///< [static, dynamic] sum of the predicted m(O) there
  std::size_t predicted = 0;          ///< cells the prediction calls occupied
  std::size_t correct = 0;            ///< of those, occupied in the ground truth
  /// held / gt of the static (0) or dynamic (1) cells, or -1 when the ground truth has none.
  double recall(int dynamic) const;
  /// Mean predicted m(O) over the static (0) or dynamic (1) cells, or -1 when none.
  double meanPredMo(int dynamic) const;
  /// correct / predicted, or -1 when the prediction calls no cell occupied.
  double precision() const;
  void add(const OccupiedCells& o);
};

struct MetricsSummary {
  std::size_t samples = 0;
  int steps = 0;
  CellMetric mse;  ///< MSE of p(O)
  Metric is;       ///< image similarity
  /// Per IS class (occupied, unknown, free): share of the scored frames (samples x steps)
  /// where the ground truth has the class and the prediction has none. It tells a
  /// prediction that never reaches p(O) >= 0.85 (a hedged one) from a misplaced one.
  std::array<double, 3> is_missing_in_pred{};
  CellMetric dynamic_mse;               ///< MSE of p(O) x ground-truth dynamic mask
  std::vector<OccupiedCells> occupied;  ///< [step], summed over samples
  /// All steps summed.
  OccupiedCells occupiedTotal() const;
  /// [agent class][step]
  std::array<std::vector<Persistence>, core::kNumAgentClasses> persistence;
  /// All steps of one class summed.
  Persistence persistenceTotal(int cls) const;
};

/// One sample's scores, each its mean over the predicted steps: what the "over samples"
/// statistics average, kept per sample for paired comparisons of models on the same samples.
struct SampleScores {
  double mse = 0, is = 0, dynamic_mse = 0;
};

/// One test sample's predicted horizon. Pointers are borrowed; layouts are the dataset's.
struct SampleView {
  const float* gt_eogm = nullptr;              ///< [steps, 2, H, W] ground truth of the predicted frames
  const float* pred_eogm = nullptr;            ///< [steps, 2, H, W] prediction
  const std::uint8_t* dynamic_mask = nullptr;  ///< [steps, H, W] ground truth, nonzero = dynamic
  /// [steps, M, 8]: id, class (core::AgentClass), x, y, yaw, length, width, speed in the
  /// ego frame of that frame; null skips object persistence for this sample.
  const float* agents = nullptr;
  const std::uint8_t* agents_valid = nullptr;  ///< [steps, M]; null = all valid
  int max_agents = 0;                          ///< M
};

/// Accumulates metrics sample by sample (memory independent of the number of samples);
/// accumulators of disjoint sample sets can be merged (e.g. one per thread).
class MetricsAccumulator {
 public:
  /// Throws core::Error for an invalid spec, steps < 1, or a persistence threshold <= 0.5
  /// (unknown cells have p(O) = 0.5 and must never count as held).
  explicit MetricsAccumulator(const core::GridSpec& spec, int steps = 15, const core::MetricsConfig& cfg = {});

  /// Score one sample and return its scores; throws core::Error for missing arrays or an
  /// agent class out of range.
  SampleScores add(const SampleView& s);
  /// Add another accumulator's samples; throws core::Error if specs or steps differ.
  void merge(const MetricsAccumulator& other);
  MetricsSummary summary() const;

  std::size_t samples() const { return samples_; }
  const core::GridSpec& spec() const { return spec_; }
  int steps() const { return steps_; }

 private:
  core::GridSpec spec_;
  int steps_;
  core::MetricsConfig cfg_;
  std::size_t samples_ = 0;
  // over samples: per step and of the per-sample step mean
  std::vector<Moments> mse_step_, is_step_, dyn_step_;
  Moments mse_all_, is_all_, dyn_all_;
  std::array<std::size_t, 3> is_missing_{};  // frames where the prediction lacks a gt class
  // over cells (squared errors): per step
  std::vector<Moments> mse_cell_, dyn_cell_;
  std::vector<OccupiedCells> occ_;  // per step
  std::array<std::vector<Persistence>, core::kNumAgentClasses> pers_;
  std::vector<float> p_gt_, p_pred_;  // scratch
};

}  // namespace ogm::eval
