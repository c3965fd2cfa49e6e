#pragma once
// Per-frame renders of a run (for `ogmsim simulate --render`): eOGM, SMGM and the 3-D
// chase view of one frame, written as numbered PNGs.
#include <filesystem>
#include <vector>

#include "core/frame.hpp"
#include "core/labeled_cloud.hpp"
#include "eval/render.hpp"

namespace ogm::eval {

struct FrameRenderOptions {
  int cell_px = 4;                             ///< eOGM / SMGM pixels per cell
  int scene_width = 1024, scene_height = 768;  ///< 3-D view [px]; 0 = no 3-D view
  ChaseCamera camera;
};

/// Writes `dir/eogm_NNNNNN.png`, `dir/smgm_NNNNNN.png` and (unless scene_width is 0)
/// `dir/scene_NNNNNN.png` for frame `index` (6 digits); `cloud` may be null. Returns the
/// files written. Throws core::Error (OSMesa unavailable, unwritable dir).
std::vector<std::filesystem::path> writeFrameRenders(Renderer& r, const core::Frame& frame,
                                                     const core::LabeledCloud* cloud, const std::filesystem::path& dir,
                                                     int index, const FrameRenderOptions& o = {});

}  // namespace ogm::eval
