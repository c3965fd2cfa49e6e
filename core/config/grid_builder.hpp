#pragma once
// Grid builder settings (predictor/grid/): ground removal, the measurement grid, the
// evidential (Dempster-Shafer) fusion, the SMGM, the segmentation-noise model and the
// dynamic mask. Plain aggregate; defaults are the reference constants (PAPER.md).
// YAML: io/grid_builder_yaml.hpp; documentation: docs/GRID.md.
#include <cstdint>
#include <string_view>
#include <vector>

#include "core/grid_spec.hpp"

namespace ogm::core {

enum class GroundMethod : std::uint8_t {
  kRegionGrowing = 0,  ///< radial height-grid region growing (Postica et al.), the baseline
  kFixedHeight = 1,    ///< z < fixed_height_threshold is ground (fails on slopes; for comparison)
  kLabels = 2,         ///< ground = core::isGround of the point's label (oracle, for tests/ablations)
};

/// "region_growing" | "fixed_height" | "labels": the names YAML files and reports use.
std::string_view groundMethodName(GroundMethod m);
/// Inverse of groundMethodName; throws core::Error naming the value and the allowed names.
GroundMethod groundMethodFromName(std::string_view name);

struct GroundRemovalConfig {
  GroundMethod method = GroundMethod::kRegionGrowing;
  // Polar height grid (region growing).
  int sectors = 360;                 ///< azimuth sectors of the polar grid [-]
  double ring_width = 0.5;           ///< radial size of a polar cell [m]
  double max_range = 40.0;           ///< polar grid radius; points beyond are judged against their sector's
                                     ///< last ring and do not shape it [m]
  double seed_radius = 3.0;          ///< rings inside this radius are seeded at the ego's ground (z = 0) [m]
  double max_slope = 0.05;           ///< ground may rise/fall this much per metre between cells [m/m]
  double max_gap = 8.0;              ///< the slope allowance covers at most this distance without ground [m]
  double max_step = 0.20;            ///< plus this step between neighbouring cells (curbs ~0.15 m) [m]
  double point_tolerance = 0.22;     ///< a point is ground if z <= local ground height + this [m]
  double vertical_spread = 0.40;     ///< a polar cell whose returns span more than this is vertical structure [m]
  double vertical_tolerance = 0.05;  ///< point tolerance in cells of vertical structure (walls, cars) [m]
  // Fixed height threshold (kFixedHeight).
  double fixed_height_threshold = 0.25;  ///< z below this is ground [m]
};

/// Segmentation-noise model: stands in for an imperfect upstream segmenter (the paper's
/// SalsaNext labels). Applied to per-point SMGM ids before the SMGM is built. Off by default.
struct SegmentationNoiseConfig {
  bool enabled = false;
  std::uint64_t seed = 1;         ///< mixed with the frame index and point index (deterministic)
  double flip_probability = 0.0;  ///< uniform confusion: a point keeps its id with 1 - p, else a
                                  ///< different class drawn from the confusion row [-]
  /// Optional 12 x 12 row-major confusion matrix over SMGM ids (row = true id, column =
  /// reported id, rows sum to 1). When set (144 entries) it replaces flip_probability.
  std::vector<double> confusion;
  double boundary_probability = 0.0;  ///< a point next to a label boundary takes its neighbour's id [-]
  double boundary_radius = 0.5;       ///< neighbours (adjacent in scan order) closer than this [m]
};

struct DynamicMaskConfig {
  double vehicle_speed = 5.0 / 3.6;  ///< car / other vehicle is dynamic above [m/s] (5 km/h)
  double other_speed = 3.0 / 3.6;    ///< bicyclist / pedestrian is dynamic above [m/s] (3 km/h)
  double length_margin = 0.4;        ///< added to the box length (total, not per side) [m]
  double width_margin = 0.4;         ///< added to the box width (total) [m]
  double agents_margin = 5.0;        ///< agent records kept when the centre is within the grid + this [m]
  int point_dilation = 1;            ///< point-derived masks (SemanticKITTI moving-*): dilate by [cells]
};

struct GridBuilderConfig {
  GridSpec grid;  ///< 128 x 128 at 0.33 m

  // Measurement grid (one measurement per cell per sweep; DESIGN.md).
  double mass_occupied = 0.95;  ///< z_O of a cell holding a non-ground return [-]
  double mass_free = 0.95;      ///< z_E of a cell a ray or a ground return passes [-]
  double mass_ego = 1.0;        ///< z_O of the ego footprint [-]
  double height_limit = 3.0;    ///< points above this (ego frame, z up from the ground) ignored [m]
  int azimuth_bins = 1440;      ///< 2-D rays cast per sweep (one per bin) [-]
  double sensor_x = 0.0;        ///< sensor position in the ego frame (rays start here) [m]
  double sensor_y = 0.0;        ///< [m]
  double ego_length = 4.5;      ///< ego footprint (centred on the origin) [m]; the pipeline
  double ego_width = 1.8;       ///< overrides these with the ego's own box [m]

  // Temporal fusion (Dempster's rule across time, ref code).
  bool temporal_fusion = true;  ///< false = each frame is its own measurement grid
  double alpha = 0.9;           ///< information ageing of the previous posterior [-]
  bool keep_conflict = false;   ///< keep Dempster's conflict K per cell (a cue for moving objects)

  // SMGM.
  bool smgm_ego_footprint = true;  ///< label the ego footprint cells ego (10), as the ref data does

  GroundRemovalConfig ground;
  SegmentationNoiseConfig noise;
  DynamicMaskConfig dynamic;
};

}  // namespace ogm::core
