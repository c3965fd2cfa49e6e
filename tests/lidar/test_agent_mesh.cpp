#include <gtest/gtest.h>

#include "lidar/agent_mesh.hpp"

using namespace ogm;
using core::FineClass;

TEST(AgentMesh, EveryShapeStaysInsideItsBoxWithItsLabel) {
  struct Case {
    FineClass shape;
    double l, w, h;
  };
  for (const Case& c : {Case{FineClass::kCar, 4.5, 1.8, 1.5}, Case{FineClass::kTruck, 7.1, 2.4, 2.4},
                        Case{FineClass::kBus, 12, 2.5, 3.4}, Case{FineClass::kBicyclist, 1.6, 0.65, 1.7},
                        Case{FineClass::kPedestrian, 0.25, 0.6, 1.75}, Case{FineClass::kMotorcyclist, 2.2, 0.9, 1.5}}) {
    const auto m = lidar::agentLocalMesh(c.shape, c.l, c.w, c.h, c.shape, 4);
    ASSERT_GT(m.triangleCount(), 10u) << core::fineClassName(c.shape);
    float zmax = 0;
    for (const auto& v : m.vertices) {
      EXPECT_LE(std::abs(v.x()), 0.5 * c.l + 1e-4) << core::fineClassName(c.shape);
      EXPECT_LE(std::abs(v.y()), 0.5 * c.w + 1e-4) << core::fineClassName(c.shape);
      EXPECT_GE(v.z(), -1e-6);
      EXPECT_LE(v.z(), c.h + 1e-4);
      zmax = std::max(zmax, v.z());
    }
    EXPECT_NEAR(zmax, c.h, 1e-3) << core::fineClassName(c.shape);  // reaches the box top
    for (auto l : m.label) EXPECT_EQ(l, static_cast<std::uint16_t>(c.shape));
    for (auto i : m.instance) EXPECT_EQ(i, 4u);
  }
}

TEST(AgentMesh, EgoIsLabeledEgoAndPlacedAtItsPose) {
  core::Agent a;
  a.is_ego = true;
  a.shape = FineClass::kCar;
  a.x = 10;
  a.y = -3;
  a.yaw = 1.0;
  EXPECT_EQ(lidar::agentLabel(a), FineClass::kEgo);
  const auto m = lidar::agentWorldMesh(a, 1);
  for (auto l : m.label) EXPECT_EQ(l, static_cast<std::uint16_t>(FineClass::kEgo));
  for (const auto& v : m.vertices) {
    const double dx = v.x() - a.x, dy = v.y() - a.y;
    const double lx = std::cos(a.yaw) * dx + std::sin(a.yaw) * dy, ly = -std::sin(a.yaw) * dx + std::cos(a.yaw) * dy;
    EXPECT_LE(std::abs(lx), 0.5 * a.length + 1e-4);
    EXPECT_LE(std::abs(ly), 0.5 * a.width + 1e-4);
  }
}
