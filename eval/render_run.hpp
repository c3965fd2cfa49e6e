#pragma once
// `ogmsim render`: comparison images of one frame, headless (OSMesa).
#include <filesystem>
#include <string>

namespace ogm::eval {

struct RenderOptions {
  /// Grids to draw from: a grids file (DIR/grids.h5 of `ogmsim simulate`, or `ogmsim grid
  /// --kitti`), or a dataset file (`ogmsim generate`; pick split and sample).
  std::filesystem::path grids;
  std::filesystem::path kitti;  ///< optional SemanticKITTI folder of the same run: points for the scene view
  std::filesystem::path pred;   ///< optional prediction file (io/predictions.hpp) of the same split
  std::string split = "test";
  std::size_t sample = 0;          ///< dataset: sample in the split; both: the prediction file's sample
  int start = 0;                   ///< grids file: frame at which the prediction's window starts
  int frame = 0;                   ///< frame index in the sequence (0 .. frames-1)
  std::string view = "grids";      ///< "grids": eOGM | SMGM (| prediction); "scene": 3-D chase view
  int cell_px = 4;                 ///< pixels per cell for "grids"
  int width = 1024, height = 768;  ///< [px] for "scene"
  std::filesystem::path out;       ///< PNG, written atomically
};

struct RenderResult {
  int width = 0, height = 0;
  std::string description;  ///< what the panels show, left to right
};

/// Throws core::Error for a missing OSMesa ("OSMesa unavailable: ..."), a frame or sample
/// out of range, a prediction file that does not match the grids, an unwritable --out.
RenderResult renderRun(const RenderOptions& o);

}  // namespace ogm::eval
