#pragma once
// Hand-built worlds for the LiDAR tests (no SUMO needed).
#include <string>

#include "core/road_geometry.hpp"
#include "core/world_state.hpp"

namespace ogm::lidar::test {

/// A state with only the ego (a car at (x, y), heading yaw) at `step` / `time`.
inline core::WorldState egoOnly(double x = 0, double y = 0, double yaw = 0, int step = 1, double time = 0.1) {
  core::WorldState s;
  s.step = step;
  s.time = time;
  s.ego_id = "ego";
  s.ego = {x, y, yaw};
  core::Agent e;
  e.id = "ego";
  e.instance = 1;
  e.is_ego = true;
  e.x = x;
  e.y = y;
  e.yaw = yaw;
  e.length = 4.5;
  e.width = 1.8;
  e.height = 1.5;
  s.agents.push_back(e);
  return s;
}

inline core::Agent car(const std::string& id, std::uint32_t inst, double x, double y, double yaw) {
  core::Agent a;
  a.id = id;
  a.instance = inst;
  a.x = x;
  a.y = y;
  a.yaw = yaw;
  a.length = 4.5;
  a.width = 1.9;
  a.height = 1.6;
  return a;
}

/// An axis-aligned building polygon [x0, x1] x [y0, y1] of height h.
inline core::Polygon box(const std::string& id, double x0, double y0, double x1, double y1, double h) {
  core::Polygon p;
  p.id = id;
  p.type = "building";
  p.shape = {{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}};
  p.params["height"] = std::to_string(h);
  return p;
}

/// A straight two-lane road along x from -L to L with sidewalks on both sides.
inline core::RoadGeometry straightStreet(double L = 100.0) {
  core::RoadGeometry g;
  auto lane = [&](const std::string& id, const std::string& edge, core::LaneKind k, double y, double w, bool rev) {
    core::Lane l;
    l.id = id;
    l.edge_id = edge;
    l.kind = k;
    l.width = w;
    l.centre =
        rev ? std::vector<Eigen::Vector3d>{{L, y, 0}, {-L, y, 0}} : std::vector<Eigen::Vector3d>{{-L, y, 0}, {L, y, 0}};
    g.lanes.push_back(l);
  };
  lane("E0_0", "E0", core::LaneKind::kSidewalk, -4.2, 2.0, false);
  lane("E0_1", "E0", core::LaneKind::kRoad, -1.6, 3.2, false);
  lane("-E0_0", "-E0", core::LaneKind::kSidewalk, 4.2, 2.0, true);
  lane("-E0_1", "-E0", core::LaneKind::kRoad, 1.6, 3.2, true);
  g.min = {-L, -10};
  g.max = {L, 10};
  return g;
}

}  // namespace ogm::lidar::test
