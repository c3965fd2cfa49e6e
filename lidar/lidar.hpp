#pragma once
// The simulated LiDAR: a World and a Sensor, producing one labeled sweep per 10 Hz
// simulation frame (core::LabeledCloud in the ego frame at the frame time).
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "core/config/sensor.hpp"
#include "core/labeled_cloud.hpp"
#include "core/road_geometry.hpp"
#include "core/world_state.hpp"
#include "lidar/sensor.hpp"
#include "lidar/world.hpp"

namespace ogm::lidar {

struct LidarOptions {
  int threads = 0;         ///< TBB threads for tracing and BVH builds (0 = all cores)
  WorldMeshOptions world;  ///< static world options
  /// Use the AVX-512 kernels where the CPU has them (default options only: no range
  /// noise or drop-out); false: the portable path. Both give the same cloud, byte for byte.
  bool simd = true;
};

/// Cost of the last sweep.
struct SweepStats {
  double update_ms = 0.0;  ///< agent mesh + BVH rebuild [ms]
  double trace_ms = 0.0;   ///< ray generation, tracing, labeling, output [ms]
  double total_ms = 0.0;   ///< both [ms]
  std::size_t rays = 0, points = 0;
};

/// Per-class reflectivity used by the intensity model (intensity = reflectivity x
/// cos(incidence)), in [0, 1].
float reflectivity(core::FineClass c);

class Lidar {
 public:
  /// Throws core::Error for an invalid sensor (e.g. rotation rate other than 10 Hz, no
  /// beams) or a world that cannot be built.
  Lidar(const core::RoadGeometry& road, const core::SensorConfig& sensor, std::uint64_t seed,
        const LidarOptions& opt = {});
  ~Lidar();
  Lidar(Lidar&&) noexcept;
  Lidar& operator=(Lidar&&) noexcept;

  /// The sweep of frame `cur` (exactly rays() rays; points = returns). With motion
  /// distortion on, the sweep covers [cur.time - 0.1 s, cur.time): each column is fired
  /// from the ego pose at its own time and sees the agents interpolated between `prev`
  /// and `cur`; points are expressed in the ego frame at `cur`. Pass prev = cur for the
  /// first frame. Noise is seeded by (seed, cur.step): same inputs, same cloud, whatever
  /// the thread count. Throws core::Error if `cur` has no ego.
  core::LabeledCloud sweep(const core::WorldState& prev, const core::WorldState& cur);
  core::LabeledCloud sweep(const core::WorldState& cur) { return sweep(cur, cur); }
  /// The same, into `out` (its buffers are reused: no allocation once warm).
  void sweep(const core::WorldState& prev, const core::WorldState& cur, core::LabeledCloud& out);

  /// Benchmark floor: the same rays as the last sweep (same origins, directions, scene,
  /// packets), traced with bare rtcIntersect16 calls and only counted. Call after sweep().
  std::size_t traceBare();

  const Sensor& sensor() const;
  const World& world() const;
  /// Instance id -> SUMO id (see World::instances()).
  const std::map<std::uint32_t, std::string>& instances() const;
  const SweepStats& lastStats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ogm::lidar
