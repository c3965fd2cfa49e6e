#include <gtest/gtest.h>

#include "fixtures.hpp"
#include "lidar/world.hpp"

using namespace ogm;
using core::FineClass;

TEST(World, RayHitsTheStaticWorldWithItsLabel) {
  auto g = lidar::test::straightStreet();
  g.polygons.push_back(lidar::test::box("wall", 20, -30, 30, 30, 10));
  const lidar::World w(g, 1);
  EXPECT_GT(w.staticTriangles(), 100u);
  auto h = w.castRay({0, 0, 2}, {1, 0, 0}, 100.0f);
  ASSERT_TRUE(h.hit);
  EXPECT_NEAR(h.t, 20.0f, 1e-4);
  EXPECT_EQ(h.label, FineClass::kBuilding);
  EXPECT_NEAR(std::abs(h.normal.x()), 1.0f, 1e-5);
  h = w.castRay({0, -1.6f, 2}, {0, 0, -1}, 100.0f);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.label, FineClass::kRoad);
  EXPECT_NEAR(h.t, 2.0f, 1e-4);
  h = w.castRay({0, -4.2f, 2}, {0, 0, -1}, 100.0f);
  EXPECT_EQ(h.label, FineClass::kSidewalk);
  EXPECT_NEAR(h.t, 1.85f, 1e-4);
  // The kerb face between the road (y = -3.2) and the sidewalk.
  h = w.castRay({0, 0, 0.07f}, {0, -1, 0}, 100.0f);
  EXPECT_EQ(h.label, FineClass::kCurb);
  EXPECT_NEAR(h.t, 3.2f, 1e-4);
  EXPECT_FALSE(w.castRay({0, 0, 2}, {0, 0, 1}, 100.0f).hit);
}

TEST(World, AgentsAreRebuiltPerFrameWithInstances) {
  lidar::World w(lidar::test::straightStreet(), 1);
  auto s = lidar::test::egoOnly();
  s.agents.push_back(lidar::test::car("veh7", 7, 10, 1.6, 0.0));
  core::Agent anon = lidar::test::car("noid", 0, -10, 1.6, 0.0);
  s.agents.push_back(anon);
  w.setAgents(s);
  EXPECT_GT(w.agentTriangles(), 0u);
  auto h = w.castRay({0, 1.6f, 0.5f}, {1, 0, 0}, 100.0f);
  ASSERT_TRUE(h.hit);
  EXPECT_EQ(h.label, FineClass::kCar);
  EXPECT_EQ(h.instance, 7u);
  EXPECT_NEAR(h.t, 10.0f - 2.25f, 1e-4);
  EXPECT_EQ(w.instances().at(7), "veh7");
  EXPECT_EQ(w.instances().at(1), "ego");
  bool anon_found = false;
  for (const auto& [id, sumo] : w.instances()) anon_found = anon_found || (sumo == "noid" && id != 0);
  EXPECT_TRUE(anon_found);
  // Next frame the car has gone.
  w.setAgents(lidar::test::egoOnly());
  h = w.castRay({0, 1.6f, 0.5f}, {1, 0, 0}, 100.0f);
  EXPECT_TRUE(!h.hit || h.label != FineClass::kCar);
}

TEST(World, MotionBlurInterpolatesAgentsBetweenSteps) {
  lidar::World w(lidar::test::straightStreet(), 1);
  auto prev = lidar::test::egoOnly(0, 0, 0, 0, 0.0);
  auto cur = lidar::test::egoOnly(0, 0, 0, 1, 0.1);
  prev.agents.push_back(lidar::test::car("c", 5, 20, 1.6, 0.0));
  cur.agents.push_back(lidar::test::car("c", 5, 22, 1.6, 0.0));
  w.setAgents(cur, &prev);
  for (float t : {0.0f, 0.5f, 1.0f}) {
    const auto h = w.castRay({0, 1.6f, 0.5f}, {1, 0, 0}, 100.0f, t);
    ASSERT_TRUE(h.hit);
    EXPECT_EQ(h.instance, 5u);
    EXPECT_NEAR(h.t, 20.0f + 2.0f * t - 2.25f, 1e-3) << t;
  }
}
