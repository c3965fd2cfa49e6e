#pragma once
// `ogmsim grid --kitti DIR`: the grid builder on SemanticKITTI-layout sweeps (ogmsim's
// exports and real SemanticKITTI sequences alike) -> grids.h5, optionally the dataset
// layout (20-frame windows) so real data reaches `predict` and `evaluate`.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/labeled_cloud.hpp"

namespace ogm::pipeline {

/// Raw label id (low 16 bits of a .label entry) -> ogmsim fine class, plus whether the
/// id means a moving object (SemanticKITTI's moving-* ids 252..259).
struct RawLabelMap {
  std::string name;                  ///< "ogmsim", "semantickitti" or the file's path
  std::vector<std::uint16_t> fine;   ///< 65536 entries: core::FineClass ids
  std::vector<std::uint8_t> moving;  ///< 65536 entries: 1 = moving object

  /// Map a cloud's raw labels in place and return per-point moving flags.
  std::vector<std::uint8_t> apply(core::LabeledCloud& cloud) const;
};

/// This project's ids (identity for 0..23, anything else undefined; nothing moving).
RawLabelMap ogmsimLabelMap();
/// SemanticKITTI's official ids (semantic-kitti.yaml: 10 car, 11 bicycle, ..., 252
/// moving-car ... 259 moving-other-vehicle) onto the fine classes (docs/GRID.md table).
RawLabelMap semanticKittiLabelMap();
/// A YAML file `{map: {raw id: fine class name}, moving: [raw ids]}`; unlisted ids map
/// to undefined. Throws core::Error naming file:line for unknown class names or ids.
RawLabelMap loadLabelMap(const std::filesystem::path& file);
/// "ogmsim" | "semantickitti" | a file. With `spec` empty, picks from a labels.yaml
/// beside the sweeps (ogmsim's when it names ego 23 / name "ogmsim", SemanticKITTI's
/// when it names ids above 23), else ogmsim's ids when ogmsim.yaml is there, else
/// SemanticKITTI's.
RawLabelMap resolveLabelMap(const std::string& spec, const std::filesystem::path& kitti_dir);

struct GridKittiOptions {
  std::filesystem::path kitti;         ///< sequence folder (velodyne/, labels/, poses.txt, ...)
  std::filesystem::path out;           ///< grids file (written atomically)
  std::string labels;                  ///< "" (auto), "ogmsim", "semantickitti" or a YAML file
  std::optional<double> mount_height;  ///< sensor above the ground [m] (KITTI: 1.73)
  std::string grid = "default";        ///< grid preset or YAML (io/grid_builder_yaml.hpp)
  std::filesystem::path dataset;       ///< also write the dataset layout here (optional)
  int stride = 20;                     ///< frames between dataset windows
  std::string split = "test";          ///< dataset split of the windows
  int max_frames = -1;                 ///< <= 0: all
  std::function<void(std::size_t, std::size_t)> progress;
};

struct GridKittiResult {
  std::size_t frames = 0;
  std::size_t windows = 0;
  nlohmann::json summary;  ///< label map, grid stage summary, timing
};

/// Throws core::Error for a bad folder, label map, grid configuration or output path.
GridKittiResult runGridKitti(const GridKittiOptions& opts);

}  // namespace ogm::pipeline
