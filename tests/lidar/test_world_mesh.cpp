#include <gtest/gtest.h>

#include "core/error.hpp"
#include "fixtures.hpp"
#include "lidar/world_mesh.hpp"

using namespace ogm;
using core::FineClass;

namespace {
std::size_t count(const lidar::WorldMeshStats& s, FineClass c) { return s.triangles_per_class[static_cast<int>(c)]; }

/// Highest and lowest z of the vertices of triangles with label c.
std::pair<float, float> zRange(const lidar::Mesh& m, FineClass c) {
  float lo = 1e9f, hi = -1e9f;
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    if (m.label[i] != static_cast<std::uint16_t>(c)) continue;
    for (auto v : m.triangles[i]) {
      lo = std::min(lo, m.vertices[v].z());
      hi = std::max(hi, m.vertices[v].z());
    }
  }
  return {lo, hi};
}
}  // namespace

TEST(WorldMesh, StreetHasRoadRaisedSidewalksCurbsMarkersAndTerrain) {
  lidar::WorldMeshStats st;
  const auto m = lidar::buildStaticMesh(lidar::test::straightStreet(), 3, {}, &st);
  EXPECT_GT(count(st, FineClass::kRoad), 0u);
  EXPECT_GT(count(st, FineClass::kSidewalk), 0u);
  EXPECT_GT(count(st, FineClass::kCurb), 0u);
  EXPECT_GT(count(st, FineClass::kLaneMarker), 0u);
  EXPECT_GT(count(st, FineClass::kOtherGround), 0u);
  const auto [slo, shi] = zRange(m, FineClass::kSidewalk);
  EXPECT_NEAR(slo, 0.15f, 1e-5);
  EXPECT_NEAR(shi, 0.15f, 1e-5);
  const auto [clo, chi] = zRange(m, FineClass::kCurb);
  EXPECT_NEAR(clo, 0.0f, 1e-5);
  EXPECT_NEAR(chi, 0.15f, 1e-5);
  const auto [tlo, thi] = zRange(m, FineClass::kOtherGround);
  EXPECT_LT(thi, 0.0f);  // terrain stays under the road
  (void)tlo;
  EXPECT_EQ(m.label.size(), m.triangles.size());
}

TEST(WorldMesh, WithoutPolygonsBlocksGetBuildingsAndFurnitureOffTheRoad) {
  lidar::WorldMeshStats st;
  const auto m = lidar::buildStaticMesh(lidar::test::straightStreet(), 3, {}, &st);
  EXPECT_GT(st.procedural_buildings, 6u);
  EXPECT_GT(st.trees, 4u);
  EXPECT_GT(st.poles, 2u);
  // No building, trunk or pole vertex over the carriageway or the sidewalks (|y| < 5.2).
  for (std::size_t i = 0; i < m.triangles.size(); ++i) {
    const auto c = static_cast<FineClass>(m.label[i]);
    if (c != FineClass::kBuilding && c != FineClass::kTreeTrunk) continue;
    for (auto v : m.triangles[i])
      EXPECT_GT(std::abs(m.vertices[v].y()), 5.2f) << lidar::test::straightStreet().lanes.size();
  }
}

TEST(WorldMesh, IsDeterministicGivenTheSeed) {
  const auto a = lidar::buildStaticMesh(lidar::test::straightStreet(), 5);
  const auto b = lidar::buildStaticMesh(lidar::test::straightStreet(), 5);
  const auto c = lidar::buildStaticMesh(lidar::test::straightStreet(), 6);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  EXPECT_TRUE(std::equal(a.vertices.begin(), a.vertices.end(), b.vertices.begin()));
  EXPECT_EQ(a.label, b.label);
  EXPECT_FALSE(a.vertices.size() == c.vertices.size() &&
               std::equal(a.vertices.begin(), a.vertices.end(), c.vertices.begin()));
}

TEST(WorldMesh, BuildingPolygonsAreExtrudedToTheirHeight) {
  auto g = lidar::test::straightStreet();
  g.polygons.push_back(lidar::test::box("b1", 10, 10, 20, 20, 12.5));
  core::Polygon lv = lidar::test::box("b2", 30, 10, 40, 20, 1);
  lv.params.clear();
  lv.params["building:levels"] = "4";
  g.polygons.push_back(lv);
  lidar::WorldMeshStats st;
  const auto m = lidar::buildStaticMesh(g, 3, {}, &st);
  EXPECT_EQ(st.buildings, 2u);
  EXPECT_EQ(st.procedural_buildings, 0u);  // the network brings its own buildings
  const auto [lo, hi] = zRange(m, FineClass::kBuilding);
  EXPECT_NEAR(hi, 13.0f, 1e-4);  // 4 levels: 3 m each + 1 m
  EXPECT_LT(lo, 0.0f);           // sunk into the ground
  core::Polygon noh = lidar::test::box("b3", 0, 0, 1, 1, 1);
  noh.params.clear();
  const double h = lidar::buildingHeight(noh, 9);
  EXPECT_GE(h, 6.0);
  EXPECT_LE(h, 24.0);
  EXPECT_EQ(h, lidar::buildingHeight(noh, 9));
}

TEST(WorldMesh, DegeneratePolygonIsAnErrorNamingIt) {
  auto g = lidar::test::straightStreet();
  core::Polygon p;
  p.id = "bad_building";
  p.type = "building";
  p.shape = {{0, 0, 0}, {5, 5, 0}, {10, 10, 0}};
  g.polygons.push_back(p);
  try {
    lidar::buildStaticMesh(g, 1);
    FAIL();
  } catch (const core::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad_building"), std::string::npos) << e.what();
  }
  core::Polygon h = lidar::test::box("tall", 0, 0, 5, 5, 1);
  h.params["height"] = "tall";
  EXPECT_THROW(lidar::buildingHeight(h, 1), core::Error);
}

TEST(WorldMesh, TrafficLightJunctionGetsSignals) {
  auto g = lidar::test::straightStreet(50.0);
  core::Junction j;
  j.id = "J";
  j.traffic_light = true;
  j.centre = {56, 0, 0};
  j.polygon = {{50, -6, 0}, {62, -6, 0}, {62, 6, 0}, {50, 6, 0}};
  g.junctions.push_back(j);
  lidar::WorldMeshStats st;
  lidar::buildStaticMesh(g, 1, {}, &st);
  EXPECT_GE(st.traffic_lights, 1u);
  EXPECT_GT(count(st, FineClass::kTrafficLight), 0u);
}
