#pragma once
// The grid stage of a run (`ogmsim simulate`, and `ogmsim grid --kitti` through the
// same class): sweep -> grid::GridBuilder -> core::Frame -> grids.h5, plus the stage's
// summary (ground-removal precision / recall against the point labels, skipped points).
#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config/grid_builder.hpp"
#include "core/frame.hpp"
#include "core/labeled_cloud.hpp"
#include "core/world_state.hpp"
#include "io/grids_h5.hpp"
#include "predictor/grid/grid_builder.hpp"

namespace ogm::pipeline {

class GridStage {
 public:
  /// Writes `file` (grids.h5 layout, io/grids_h5.hpp); `source` names the input. Throws
  /// core::Error for an invalid configuration or an unwritable file.
  GridStage(const core::GridBuilderConfig& cfg, const std::filesystem::path& file, const std::string& source,
            bool score_ground = true);
  ~GridStage();

  /// Build one simulated frame from its sweep and world state (dynamic mask and agents
  /// from the tracks) and append it. Returns the frame; lastMs() is the builder's time.
  const core::Frame& add(const core::LabeledCloud& cloud, const core::WorldState& ws);
  /// Build one frame without tracks (real sweeps): dynamic mask from per-point moving
  /// flags (may be empty = no mask), no agents.
  const core::Frame& add(const core::LabeledCloud& cloud, const core::Pose2& ego_pose, int step, double time,
                         const std::vector<std::uint8_t>& moving);
  double lastMs() const { return last_ms_; }
  /// Time of the last frame's scoring and file append [ms].
  double lastWriteMs() const { return last_write_ms_; }
  /// Close the file; throws core::Error on failure.
  void finish();

  /// {"ground_removal": {"method", "precision", "recall", "precision_all_points",
  ///  "recall_all_points", "points_scored"}, "non_finite_points", "above_height_limit_points",
  ///  "outside_grid_points", "frames"}.
  nlohmann::json summary() const;
  const grid::GroundMetrics& groundInGrid() const { return in_grid_; }
  const grid::GridBuilder& builder() const { return builder_; }

 private:
  void record(const core::LabeledCloud& cloud);
  grid::GridBuilder builder_;
  std::unique_ptr<io::GridsWriter> writer_;
  core::Frame frame_;
  bool score_ = true;
  grid::GroundMetrics in_grid_, all_;
  std::size_t non_finite_ = 0, above_ = 0, outside_ = 0, frames_ = 0;
  double last_ms_ = 0, last_write_ms_ = 0;
};

}  // namespace ogm::pipeline
