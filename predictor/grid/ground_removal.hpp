#pragma once
// Ground point removal, pluggable (core::GroundMethod). The baseline is a radial
// height-grid region growing in the spirit of Postica et al., "Robust Moving Objects
// Detection in Lidar Data Exploiting Visual Cues" (IROS 2016), the method of the
// reference pipeline: a polar grid of minimum heights grown outwards from the ego's
// ground, each cell accepted as ground when its lowest return lies within a step +
// slope tolerance of a neighbouring ground cell; a point is ground when it lies within
// a tolerance of its cell's ground height.
#include <cstdint>
#include <memory>
#include <string_view>
#include <vector>

#include "core/config/grid_builder.hpp"
#include "core/labeled_cloud.hpp"
#include "predictor/grid/sweep_geometry.hpp"

namespace ogm::grid {

class GroundRemover {
 public:
  virtual ~GroundRemover() = default;
  virtual std::string_view name() const = 0;
  /// ground[i] = 1 for a ground point, 0 otherwise (non-finite points: 0). `geo` must be
  /// computed for `cloud`. Resizes `ground` to the cloud size.
  virtual void classify(const core::LabeledCloud& cloud, const SweepGeometry& geo,
                        std::vector<std::uint8_t>& ground) = 0;
};

/// The remover for `cfg.method`; throws core::Error for invalid parameters.
std::unique_ptr<GroundRemover> makeGroundRemover(const core::GroundRemovalConfig& cfg);

/// Convenience: classify a cloud with rays from the ego origin.
std::vector<std::uint8_t> removeGround(const core::LabeledCloud& cloud, const core::GroundRemovalConfig& cfg);

/// Precision / recall of the ground class against the point labels. Truth: ground =
/// core::isGround (road, lane marker, sidewalk, walkable, other ground). Curb points are
/// excluded from the counts (neither ground nor non-ground; docs/GRID.md); so are
/// non-finite points.
struct GroundMetrics {
  std::uint64_t tp = 0, fp = 0, fn = 0, tn = 0;
  std::uint64_t ignored = 0;  ///< curb and non-finite points
  double precision() const { return tp + fp ? static_cast<double>(tp) / static_cast<double>(tp + fp) : 1.0; }
  double recall() const { return tp + fn ? static_cast<double>(tp) / static_cast<double>(tp + fn) : 1.0; }
  GroundMetrics& operator+=(const GroundMetrics& o);
};

/// Score `ground` (from a remover) on `cloud`. With `spec`, only points inside that
/// grid's extent count (those that shape the grids); without, every point.
GroundMetrics groundMetrics(const core::LabeledCloud& cloud, const std::vector<std::uint8_t>& ground,
                            const core::GridSpec* spec = nullptr);

}  // namespace ogm::grid
