#pragma once
// The static road world as loaded from a SUMO network and its additional files:
// what the LiDAR world mesh is built from. World frame, metres.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace ogm::core {

enum class LaneKind { kRoad, kBikeLane, kSidewalk, kCrossing, kWalkingArea };

struct Lane {
  std::string id;
  std::string edge_id;
  LaneKind kind = LaneKind::kRoad;
  std::vector<Eigen::Vector3d> centre;  ///< centre line (x, y, z) [m]
  double width = 3.2;                   ///< [m]
  std::vector<std::string> allowed;     ///< SUMO vehicle classes allowed
};

struct Junction {
  std::string id;
  std::vector<Eigen::Vector3d> polygon;  ///< outline [m]
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  bool traffic_light = false;
};

/// A polygon from an additional file (`<poly>`), e.g. a building footprint.
struct Polygon {
  std::string id;
  std::string type;                    ///< e.g. "building", "forest", "parking"
  std::vector<Eigen::Vector3d> shape;  ///< outline [m]
  bool fill = true;
  std::map<std::string, std::string> params;  ///< `<param key=... value=...>` (e.g. height)
};

/// A point of interest (`<poi>`), e.g. a tree or a pole.
struct Poi {
  std::string id;
  std::string type;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::map<std::string, std::string> params;
};

struct RoadGeometry {
  std::vector<Lane> lanes;
  std::vector<Junction> junctions;
  std::vector<Polygon> polygons;
  std::vector<Poi> pois;
  Eigen::Vector2d min = Eigen::Vector2d::Zero();  ///< network boundary [m]
  Eigen::Vector2d max = Eigen::Vector2d::Zero();

  bool empty() const { return lanes.empty() && junctions.empty() && polygons.empty() && pois.empty(); }
};

}  // namespace ogm::core
