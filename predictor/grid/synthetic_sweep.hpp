#pragma once
// A small analytic LiDAR for tests and benchmarks of the grid builder: a spinning
// multi-beam sensor over piecewise-planar ground (a road, raised sidewalks with curb
// faces, an optional ramp) and oriented boxes (cars, walls), ray-cast in closed form.
// Not a substitute for lidar/ (Embree): it exists so predictor/grid can be tested and
// benchmarked with core only.
#include <cstdint>
#include <vector>

#include "core/labeled_cloud.hpp"

namespace ogm::grid {

struct SyntheticBox {
  double x = 0, y = 0, yaw = 0;       ///< centre in the ego frame [m, rad]
  double length = 4.5, width = 1.8;   ///< [m]
  double bottom = 0.0, height = 1.5;  ///< above the ground under its centre [m]
  std::uint16_t label = 1;            ///< FineClass id
  std::uint32_t instance = 0;
};

struct SyntheticScene {
  // Sensor (defaults: the waymo-top preset).
  int beams = 64;
  int columns = 2650;
  double elevation_max_deg = 2.4, elevation_min_deg = -17.6;
  double mount_height = 2.1;  ///< above the ground at the origin [m]
  double max_range = 75.0;    ///< [m]
  // Ground: road |y| <= road_half_width at z = ramp(x); sidewalks beyond, raised by curb_height.
  bool has_ground = true;
  double road_half_width = 7.0;  ///< [m]; <= 0: road everywhere
  double curb_height = 0.15;     ///< [m]
  double ramp_start = 1e9;       ///< ground rises with ramp_slope for x > ramp_start [m]
  double ramp_slope = 0.0;       ///< [m/m]
  std::vector<SyntheticBox> boxes;
};

/// Ground height at (x, y) (ego frame) [m].
double syntheticGround(const SyntheticScene& scene, double x, double y);

/// Cast every beam x column ray; rays without a hit within max_range give no point.
/// Points are in the ego frame (origin on the ground under the sensor).
core::LabeledCloud syntheticSweep(const SyntheticScene& scene);

/// A dense urban street for benchmarks: road, sidewalks, building walls both sides,
/// parked and moving cars, poles.
SyntheticScene syntheticStreet();

}  // namespace ogm::grid
