#pragma once
// The grids of one run: DIR/grids.h5 of `ogmsim simulate` and the output of
// `ogmsim grid --kitti`. Datasets (T = frames):
//   eogm          float32 [T, 2, H, W]   (m(O), m(E)), fused posterior
//   smgm          uint8   [T, H, W]      (the 12 SMGM ids)
//   dynamic_mask  uint8   [T, H, W]
//   ego_pose      float64 [T, 3]         (x, y, yaw in the world)
//   agents        float32 [T, M, 8]      (id, class, x, y, yaw, length, width, speed; ego frame)
//   agents_valid  uint8   [T, M]
//   step          int32   [T];  time float64 [T]
//   conflict      float32 [T, H, W]      (only when the builder keeps Dempster's conflict)
// Root attributes: format "ogmsim-grids", version, rows, cols, resolution, max_agents,
// label_map (JSON), grid_config (JSON), provenance (JSON), source. h5py reads it directly.
// Public API in plain C++ types (HDF5 stays inside io/).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/frame.hpp"
#include "core/grid_spec.hpp"

namespace ogm::io {

struct GridsAttributes {
  core::GridSpec grid;
  int max_agents = 64;      ///< M: agent rows per frame (nearest to the ego kept, ties by id)
  bool conflict = false;    ///< a `conflict` dataset is written
  std::string label_map;    ///< JSON; "" = io::defaultLabelMapJson()
  std::string grid_config;  ///< JSON: the resolved grid-builder configuration
  std::string provenance;   ///< JSON: pipeline::provenance() (+ anything the writer adds)
  std::string source;       ///< what the grids were built from (scenario file, KITTI folder)
};

/// Appends frames to a grids file. Creates (truncates) `path`; callers wanting
/// atomicity write to an io::AtomicPath's tmp(). Throws core::Error naming the file.
class GridsWriter {
 public:
  GridsWriter(const std::filesystem::path& path, const GridsAttributes& attrs);
  ~GridsWriter();
  GridsWriter(const GridsWriter&) = delete;
  GridsWriter& operator=(const GridsWriter&) = delete;

  /// Append one frame; `conflict` (cells) is required iff attrs.conflict. Throws
  /// core::Error when the frame's grids do not match the file's grid.
  void append(const core::Frame& frame, const std::vector<float>* conflict = nullptr);
  std::size_t frames() const;
  void close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct GridsFile {
  GridsAttributes attributes;
  std::vector<core::Frame> frames;
  std::vector<std::vector<float>> conflict;  ///< per frame, when present
};

/// Read a whole grids file. Throws core::Error naming the file when it is missing, not
/// HDF5, or not an ogmsim grids file.
GridsFile readGrids(const std::filesystem::path& path);

}  // namespace ogm::io
