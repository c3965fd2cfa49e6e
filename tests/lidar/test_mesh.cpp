#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "lidar/mesh.hpp"

using namespace ogm;
using Eigen::Vector3d;

namespace {
double meshArea(const lidar::Mesh& m) {
  double a = 0;
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f u = m.vertices[t[1]] - m.vertices[t[0]], v = m.vertices[t[2]] - m.vertices[t[0]];
    a += 0.5 * u.cross(v).norm();
  }
  return a;
}
}  // namespace

TEST(Mesh, ConcavePolygonTriangulatesToItsArea) {
  // An L shape (area 3), clockwise, with a repeated and a collinear vertex.
  const std::vector<Vector3d> ring = {{0, 0, 0}, {0, 2, 0},   {1, 2, 0}, {1, 1, 0},
                                      {2, 1, 0}, {2, 0.5, 0}, {2, 0, 0}, {2, 0, 0}};
  lidar::Mesh m;
  ASSERT_TRUE(m.addPolygon(ring, 0.0, core::FineClass::kRoad));
  EXPECT_EQ(m.triangleCount(), 4u);
  EXPECT_NEAR(meshArea(m), 3.0, 1e-6);
  for (auto l : m.label) EXPECT_EQ(l, static_cast<std::uint16_t>(core::FineClass::kRoad));
}

TEST(Mesh, DegeneratePolygonsAddNothing) {
  lidar::Mesh m;
  EXPECT_FALSE(m.addPolygon({{0, 0, 0}, {1, 1, 0}}, 0.0, core::FineClass::kRoad));
  EXPECT_FALSE(m.addPolygon({{0, 0, 0}, {1, 1, 0}, {2, 2, 0}}, 0.0, core::FineClass::kRoad));
  EXPECT_EQ(m.triangleCount(), 0u);
}

TEST(Mesh, BoxIsClosedWithTheRightSize) {
  lidar::Mesh m;
  m.addBox(1, 2, 0, 0.0, 4, 2, 1, core::FineClass::kCar, 9);
  EXPECT_EQ(m.triangleCount(), 12u);
  EXPECT_NEAR(meshArea(m), 2 * (4 * 2 + 4 * 1 + 2 * 1), 1e-5);
  for (const auto& v : m.vertices) {
    EXPECT_NEAR(std::abs(v.x() - 1), 2.0, 1e-6);
    EXPECT_NEAR(std::abs(v.y() - 2), 1.0, 1e-6);
  }
  for (auto i : m.instance) EXPECT_EQ(i, 9u);
}

TEST(Mesh, ExtrusionHasWallsAndRoof) {
  lidar::Mesh m;
  ASSERT_TRUE(m.addExtrusion({{0, 0, 0}, {10, 0, 0}, {10, 5, 0}, {0, 5, 0}}, 0.0, 7.0, core::FineClass::kBuilding,
                             core::FineClass::kBuilding));
  EXPECT_NEAR(meshArea(m), 2 * (10 + 5) * 7.0 + 50.0, 1e-4);
  float zmax = 0;
  for (const auto& v : m.vertices) zmax = std::max(zmax, v.z());
  EXPECT_FLOAT_EQ(zmax, 7.0f);
}
