#pragma once
// Low-poly agent meshes scaled to the SUMO box (length x width x height), in the box's
// own frame: origin on the ground under the box centre, x forward, y left, z up.
#include "core/world_state.hpp"
#include "lidar/mesh.hpp"

namespace ogm::lidar {

/// The mesh of one agent by its shape: car (body + cabin + wheels), truck (cab + cargo
/// box), bus, bicyclist / motorcyclist (vehicle + rider, one label), pedestrian (legs,
/// torso, head, arms); anything else a box. Every triangle gets `label` (the agent's
/// shape, or ego for the ego) and `instance`; the mesh stays inside the box.
Mesh agentLocalMesh(core::FineClass shape, double length, double width, double height, core::FineClass label,
                    std::uint32_t instance);
/// The label an agent's points get: ego for the ego, else its shape.
core::FineClass agentLabel(const core::Agent& a);
/// agentLocalMesh for an agent, placed at its box pose (x, y, z, yaw) in the world.
Mesh agentWorldMesh(const core::Agent& a, std::uint32_t instance);
/// Move a local mesh's vertices to a pose (x, y, z, yaw), writing into `out` (resized).
void placeVertices(const Mesh& local, double x, double y, double z, double yaw, std::vector<Eigen::Vector3f>& out);

}  // namespace ogm::lidar
