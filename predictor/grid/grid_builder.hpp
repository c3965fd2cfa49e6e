#pragma once
// The grid builder: one LiDAR sweep (ego frame, labelled points) -> measurement grid ->
// eOGM fused over time -> SMGM (DESIGN.md "Evidential occupancy grid"). The same code
// runs on simulated sweeps and on SemanticKITTI ones. Stateful: it keeps the previous
// posterior and ego pose for temporal fusion; reset() starts a new sequence.
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/config/grid_builder.hpp"
#include "core/frame.hpp"
#include "core/grids.hpp"
#include "core/labeled_cloud.hpp"
#include "core/pose.hpp"
#include "core/world_state.hpp"
#include "predictor/grid/ground_removal.hpp"
#include "predictor/grid/sweep_geometry.hpp"

namespace ogm::grid {

/// Per-sweep counts.
struct SweepStats {
  std::size_t points = 0;        ///< in the cloud
  std::size_t non_finite = 0;    ///< skipped: NaN or infinite coordinate
  std::size_t above_limit = 0;   ///< skipped: above the height limit (finite)
  std::size_t outside_grid = 0;  ///< finite, below the limit, outside the grid (still bound their ray)
  std::size_t ground = 0;        ///< classified ground
  std::size_t occupied_cells = 0, free_cells = 0;  ///< in the measurement grid (ego footprint counted occupied)
};

/// Throws core::Error naming the parameter for an invalid configuration (masses outside
/// [0, 1], alpha outside [0, 1], non-positive height limit or bins, bad grid spec, ...).
void validate(const core::GridBuilderConfig& cfg);

class GridBuilder {
 public:
  /// Validates `cfg` (see validate()).
  explicit GridBuilder(const core::GridBuilderConfig& cfg);
  ~GridBuilder();
  GridBuilder(GridBuilder&&) noexcept;
  GridBuilder& operator=(GridBuilder&&) noexcept;

  const core::GridBuilderConfig& config() const { return cfg_; }
  const core::GridSpec& spec() const { return cfg_.grid; }

  /// Forget the posterior (next sweep starts a new sequence).
  void reset();
  /// The ego footprint (centred on the ego origin) that gets z_O = mass_ego [m].
  void setEgoFootprint(double length, double width);

  /// Process one sweep taken with the ego at `ego_pose` (world). `frame_index` seeds the
  /// segmentation-noise model. Empty clouds give an all-unknown measurement (plus the
  /// ego footprint). Returns this sweep's counts.
  const SweepStats& addSweep(const core::LabeledCloud& cloud, const core::Pose2& ego_pose,
                             std::uint64_t frame_index = 0);

  const core::EvidentialGrid& eogm() const { return posterior_; }    ///< fused posterior
  const core::EvidentialGrid& measurement() const { return meas_; }  ///< this sweep alone
  const core::SemanticGrid& smgm() const { return smgm_; }
  const std::vector<float>& conflict() const { return conflict_; }           ///< K per cell (keep_conflict)
  const std::vector<std::uint8_t>& groundMask() const { return ground_; }    ///< per point of the last cloud
  const std::vector<std::uint8_t>& pointSmgm() const { return point_ids_; }  ///< per point, after noise
  const SweepStats& stats() const { return stats_; }

 private:
  void castRays();
  core::GridBuilderConfig cfg_;
  std::unique_ptr<GroundRemover> remover_;
  SweepGeometry geo_;
  // occ_, free_ and counts_ hold one spare cell past the grid (see addSweep).
  std::vector<std::uint8_t> ground_, point_ids_, occ_, free_, ego_cells_mask_;
  std::vector<std::size_t> ego_cells_;
  struct GroundPoint {
    std::uint32_t cell, bin;
    float range;
  };
  std::vector<GroundPoint> ground_pts_;  ///< sized to the largest cloud so far
  std::vector<float> bin_occ_, bin_end_;
  // SMGM counts per (cell, id): the low 8 bits here (a compact array the per-point pass
  // keeps in cache), each carry of 256 in counts_hi_ (flagged per cell). All zero
  // between sweeps (rows cleared as they are resolved).
  std::vector<std::uint8_t> counts_;
  std::vector<std::uint32_t> counts_hi_;
  std::vector<std::uint8_t> counts_hi_cell_;
  bool counts_dirty_ = false;  ///< set while a sweep's counts are in counts_
  // Per azimuth bin, the cells its 2-D ray visits and the distance at which it leaves
  // each (castRays(); computed on the first sweep, configuration only): bin b's entries
  // are [ray_start_[b], ray_start_[b + 1]).
  std::vector<std::uint32_t> ray_start_, ray_cells_;
  std::vector<float> ray_t_;
  core::EvidentialGrid meas_, posterior_, shifted_;
  core::SemanticGrid smgm_;
  std::vector<float> conflict_;
  std::optional<core::Pose2> prev_pose_;
  SweepStats stats_;
};

/// One dataset frame from a simulated step: the sweep through `builder` (ego footprint
/// from the ego's box), dynamic mask and agent records from the world state's tracks.
core::Frame buildFrame(GridBuilder& builder, const core::LabeledCloud& cloud, const core::WorldState& ws);

}  // namespace ogm::grid
