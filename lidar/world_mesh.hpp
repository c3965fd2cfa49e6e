#pragma once
// The static LiDAR world built from a SUMO road network (core::RoadGeometry): road
// surfaces, raised sidewalks with curb faces, crossings, lane markers, terrain following
// the network's elevation, buildings, trees, poles, signs and traffic lights. Where the
// network brings no polygons / POIs, buildings and street furniture are placed
// procedurally along the blocks (seeded, deterministic). No Embree here.
#include <array>
#include <cstdint>

#include "core/road_geometry.hpp"
#include "lidar/mesh.hpp"

namespace ogm::lidar {

struct WorldMeshOptions {
  double sidewalk_height_m = 0.15;      ///< kerb height of sidewalks and walking areas [m]
  double terrain_margin_m = 80.0;       ///< terrain beyond the network boundary [m]
  double terrain_cell_m = 5.0;          ///< terrain grid step [m] (coarsened for huge networks)
  double terrain_drop_m = 0.08;         ///< terrain sits this far below the road surface [m]
  bool lane_markers = true;             ///< dashed / edge lines and zebra stripes
  bool procedural_buildings = true;     ///< place buildings along blocks if no building polygons
  bool procedural_props = true;         ///< place trees, lamps and signs along blocks if no POIs
  double building_height_min_m = 6.0;   ///< seeded default height range for buildings [m]
  double building_height_max_m = 24.0;  ///< without a `height` / `building:levels` param [m]
};

/// What was built (for tests, logs and docs).
struct WorldMeshStats {
  std::array<std::size_t, core::kNumFineClasses> triangles_per_class{};
  std::size_t buildings = 0, trees = 0, poles = 0, signs = 0, traffic_lights = 0;
  std::size_t procedural_buildings = 0;  ///< of `buildings`, how many were placed procedurally
};

/// Build the static mesh. Throws core::Error naming the polygon if a building or area
/// polygon is degenerate (fewer than 3 distinct vertices, zero area, non-finite values),
/// or if a lane has a non-finite coordinate or non-positive width.
Mesh buildStaticMesh(const core::RoadGeometry& road, std::uint64_t seed, const WorldMeshOptions& opt = {},
                     WorldMeshStats* stats = nullptr);

/// Throws core::Error "polygon 'ID' (type T): ..." if `p` cannot be meshed.
void validatePolygon(const core::Polygon& p);

/// Building height [m] from the polygon's params (`height`, else `building:levels` x 3 m)
/// or, without them, a seeded default in [min, max]. Throws core::Error for a param that
/// is not a positive number.
double buildingHeight(const core::Polygon& p, std::uint64_t seed, const WorldMeshOptions& opt = {});

}  // namespace ogm::lidar
