#pragma once
// The ray-traced world: the static mesh (built once from the road network at high BVH
// quality) and the agents (low-poly prototypes per shape and size, instanced at each
// agent's box pose every frame under a top-level BVH rebuilt at low quality, optionally
// motion-blurred between two simulation steps). Embree stays behind the pimpl.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "core/labels.hpp"
#include "core/road_geometry.hpp"
#include "core/world_state.hpp"
#include "lidar/world_mesh.hpp"

namespace ogm::lidar {

class Lidar;

class World {
 public:
  /// Builds the static mesh and its BVH. Throws core::Error for a degenerate polygon or
  /// lane (see buildStaticMesh) or if Embree fails. `threads` = 0: all cores (TBB).
  World(const core::RoadGeometry& road, std::uint64_t seed, const WorldMeshOptions& opt = {}, int threads = 0);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  /// Place the agents of `cur`. With `prev` (motion), each agent's mesh moves linearly
  /// from its pose in `prev` (time 0) to its pose in `cur` (time 1); an agent new in
  /// `cur` stands still. `skip_ego` leaves the ego's own body out.
  void setAgents(const core::WorldState& cur, const core::WorldState* prev = nullptr, bool skip_ego = false);

  struct Hit {
    bool hit = false;
    float t = 0.0f;  ///< distance along the unit direction [m]
    core::FineClass label = core::FineClass::kUndefined;
    std::uint32_t instance = 0;
    Eigen::Vector3f normal = Eigen::Vector3f::Zero();  ///< unit geometric normal (world)
  };
  /// Closest hit of one ray (world frame, unit `dir`) within (0, tmax]; `time` in [0, 1]
  /// for motion-blurred agents. For tests and tools; sweeps use packets.
  Hit castRay(const Eigen::Vector3f& origin, const Eigen::Vector3f& dir, float tmax, float time = 1.0f) const;

  const WorldMeshStats& stats() const;
  std::size_t staticTriangles() const;
  std::size_t agentTriangles() const;
  /// Instance id -> SUMO id of every agent placed so far (ego included). Agents come with
  /// their numeric id from the simulator (Agent::instance); one without (0) gets the next
  /// free id on first sight.
  const std::map<std::uint32_t, std::string>& instances() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  friend class Lidar;
};

}  // namespace ogm::lidar
