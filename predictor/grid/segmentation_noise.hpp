#pragma once
// Segmentation-noise model: per-point SMGM ids as an imperfect segmenter would report
// them (the paper's SMGMs come from SalsaNext's predicted labels, not true ones).
// Two effects, both seeded and deterministic (a counter-based hash of seed, frame and
// point index, so results do not depend on evaluation order):
//  - confusion: a point of true id t reports id j with probability C[t][j] (a 12 x 12
//    matrix, or uniform flips with flip_probability to the other ids 1..11);
//  - boundary errors: a point adjacent in scan order to a point of another id, closer
//    than boundary_radius, takes that neighbour's id with boundary_probability.
#include <cstdint>
#include <vector>

#include "core/config/grid_builder.hpp"
#include "core/labeled_cloud.hpp"

namespace ogm::grid {

/// Throws core::Error for probabilities outside [0, 1] or a confusion matrix that is not
/// 12 x 12 with non-negative rows summing to 1 (within 1e-6).
void validateNoise(const core::SegmentationNoiseConfig& cfg);

/// Apply the model to `ids` (per-point SMGM ids of `cloud`, modified in place). Does
/// nothing when cfg.enabled is false.
void applySegmentationNoise(const core::LabeledCloud& cloud, const core::SegmentationNoiseConfig& cfg,
                            std::uint64_t frame_index, std::vector<std::uint8_t>& ids);

/// Per-point mean IoU of `predicted` against `truth` over the SMGM ids 1..11 present in
/// the truth (points reported as an absent class still cost their true class an FN);
/// 1 when the truth has no observed point.
double pointMiou(const std::vector<std::uint8_t>& truth, const std::vector<std::uint8_t>& predicted);

/// The per-point mIoU the model yields on `clouds` (frame index = position in the
/// vector), noise forced on. This is the figure to state next to results.
double segmentationMiou(const std::vector<core::LabeledCloud>& clouds, const core::SegmentationNoiseConfig& cfg);

/// Calibrate `base` to a target per-point mIoU on `clouds` by bisection on the noise
/// strength: flip_probability when no confusion matrix is set, else the blend
/// (1 - s) I + s C written back into the matrix. Boundary errors are kept as set.
/// Returns the calibrated config (enabled) and, in `achieved`, its mIoU and in `strength`
/// the s found. Throws core::Error when the target is outside (0, 1] or unreachable with
/// boundary errors alone.
core::SegmentationNoiseConfig calibrateNoise(const std::vector<core::LabeledCloud>& clouds,
                                             core::SegmentationNoiseConfig base, double target_miou,
                                             double* achieved = nullptr, double* strength = nullptr);

}  // namespace ogm::grid
