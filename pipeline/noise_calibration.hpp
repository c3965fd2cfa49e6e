#pragma once
// Calibration of the segmentation-noise model (predictor/grid/segmentation_noise.hpp) to
// a target per-point mIoU on simulated sweeps, for `ogmsim calibrate-noise`. The paper's
// SMGMs come from SalsaNext's predicted labels (about 59.5 % mIoU on SemanticKITTI), so
// the main "ours" row of docs/RESULTS.md trains on SMGMs made with a calibrated model.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config/grid_builder.hpp"

namespace ogm::pipeline {

struct NoiseCalibrationOptions {
  std::vector<std::filesystem::path> kitti_dirs;  ///< SemanticKITTI-layout folders with labels
  double target_miou = 0.595;                     ///< per-point mIoU over SMGM ids 1..11 [-]
  std::size_t frames_per_dir = 0;                 ///< 0 = all frames; else the first N of each folder
  core::SegmentationNoiseConfig base;             ///< boundary errors, seed, optional confusion matrix
};

struct NoiseCalibrationResult {
  core::SegmentationNoiseConfig noise;  ///< calibrated (enabled)
  double achieved_miou = 0;             ///< on the calibration sweeps
  double clean_miou = 0;                ///< with the base model at strength 0 (boundary errors only)
  /// Calibrated strength s: flip_probability, or the blend (1 - s) I + s C of a base matrix.
  double strength = 0;
  std::size_t frames = 0, points = 0;
  nlohmann::json toJson() const;
};

/// Reads the sweeps and bisects on the noise strength (grid::calibrateNoise). Throws
/// core::Error for a folder without labels, no frames, or an unreachable target.
NoiseCalibrationResult calibrateNoise(const NoiseCalibrationOptions& o);

/// A grid-builder YAML file (io/grid_builder_yaml.hpp schema) holding the default grid
/// settings with `smgm.noise` set to `noise`; comment lines first.
std::string noiseGridYaml(const core::SegmentationNoiseConfig& noise, const std::string& comment);

}  // namespace ogm::pipeline
