#pragma once
// A labeled triangle soup and the primitives the LiDAR world is made of (boxes, prisms,
// ellipsoids, strips, extruded polygons). Plain geometry, no Embree: lidar::World turns
// it into Embree geometry. Every triangle carries its fine class and instance id.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "core/labels.hpp"

namespace ogm::lidar {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;                ///< [m]
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< vertex indices
  std::vector<std::uint16_t> label;                     ///< FineClass id per triangle
  std::vector<std::uint32_t> instance;                  ///< instance id per triangle (0 = none)

  std::size_t triangleCount() const { return triangles.size(); }
  void clear();
  /// Append `other` (vertices, triangles re-indexed, labels, instances).
  void append(const Mesh& other);

  void addTriangle(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, core::FineClass cls,
                   std::uint32_t inst = 0);
  /// Quad a-b-c-d (two triangles a-b-c, a-c-d).
  void addQuad(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, const Eigen::Vector3f& d,
               core::FineClass cls, std::uint32_t inst = 0);
  /// Oriented box: footprint centre (x, y), bottom z0, heading yaw [rad], size l x w x h.
  void addBox(double x, double y, double z0, double yaw, double l, double w, double h, core::FineClass cls,
              std::uint32_t inst = 0);
  /// Vertical prism (a cylinder with `sides` faces, capped) of radius r from z0 to z1.
  void addPrism(double x, double y, double z0, double z1, double r, int sides, core::FineClass cls,
                std::uint32_t inst = 0);
  /// Ellipsoid with semi-axes (rx, ry, rz) around c, `seg` segments around, seg/2 rings.
  void addEllipsoid(const Eigen::Vector3d& c, double rx, double ry, double rz, int seg, core::FineClass cls,
                    std::uint32_t inst = 0);
  /// A strip between two polylines of equal length (left[i], right[i]).
  void addStrip(const std::vector<Eigen::Vector3d>& left, const std::vector<Eigen::Vector3d>& right,
                core::FineClass cls, std::uint32_t inst = 0);
  /// A planar-ish polygon (outline, any orientation) triangulated by ear clipping, lifted
  /// by dz. Returns false (adding nothing) for a degenerate outline.
  bool addPolygon(const std::vector<Eigen::Vector3d>& ring, double dz, core::FineClass cls, std::uint32_t inst = 0);
  /// A prism over a polygon footprint: walls from each vertex's z + z0 to base + z1, roof at
  /// the top (the roof is flat at min(z) + z1). Returns false for a degenerate outline.
  bool addExtrusion(const std::vector<Eigen::Vector3d>& ring, double z0, double z1, core::FineClass wall_cls,
                    core::FineClass roof_cls, std::uint32_t inst = 0);
};

/// Polygon clean-up used by every polygon consumer: drops repeated and collinear
/// vertices and a closing vertex equal to the first. The result may have < 3 vertices.
std::vector<Eigen::Vector3d> cleanRing(const std::vector<Eigen::Vector3d>& ring);
/// Signed area of a ring's xy projection (positive counter-clockwise) [m^2].
double signedArea(const std::vector<Eigen::Vector3d>& ring);
/// Ear-clipping triangulation of a simple polygon (xy projection); returns index
/// triples into `ring`, empty if the ring is degenerate. A self-intersecting ring falls
/// back to a fan from the first vertex.
std::vector<std::array<std::uint32_t, 3>> triangulate(const std::vector<Eigen::Vector3d>& ring);

}  // namespace ogm::lidar
