#include <gtest/gtest.h>

#include "core/error.hpp"
#include "predictor/grid/dynamic_mask.hpp"

using namespace ogm;

namespace {
core::Agent agent(core::AgentClass cls, double x, double y, double yaw, double speed, std::uint32_t id = 2) {
  core::Agent a;
  a.cls = cls;
  a.instance = id;
  a.x = x;
  a.y = y;
  a.yaw = yaw;
  a.speed = speed;
  a.length = 4.0;
  a.width = 2.0;
  return a;
}
std::size_t count(const std::vector<std::uint8_t>& m) {
  std::size_t n = 0;
  for (auto v : m) n += v;
  return n;
}
}  // namespace

TEST(DynamicMask, SpeedThresholds) {
  const core::DynamicMaskConfig cfg;
  EXPECT_FALSE(grid::isDynamic(core::AgentClass::kCar, 5.0 / 3.6 - 1e-3, cfg));
  EXPECT_TRUE(grid::isDynamic(core::AgentClass::kCar, 5.0 / 3.6 + 1e-3, cfg));
  EXPECT_FALSE(grid::isDynamic(core::AgentClass::kOtherVehicle, 4.0 / 3.6, cfg));
  EXPECT_TRUE(grid::isDynamic(core::AgentClass::kPedestrian, 4.0 / 3.6, cfg));
  EXPECT_TRUE(grid::isDynamic(core::AgentClass::kBicyclist, 3.0 / 3.6 + 1e-3, cfg));
  EXPECT_FALSE(grid::isDynamic(core::AgentClass::kBicyclist, 3.0 / 3.6 - 1e-3, cfg));
}

TEST(DynamicMask, BoxEnlargedByMargins) {
  // 0.1 m cells so the box extent reads off directly: a 4 x 2 m car + 0.4 m each way.
  const core::GridSpec s{40, 40, 0.1};
  core::DynamicMaskConfig cfg;
  const auto car = agent(core::AgentClass::kCar, 0.0, 0.0, 0.0, 10.0);
  const auto m = grid::dynamicMask(s, {}, {car}, cfg);
  // Cells whose centre lies within 4.4 x 2.4 m: 44 x 24 cells (centres at 0.05 + k 0.1).
  EXPECT_EQ(count(m), 40u * 24u);  // clipped by the 4 m wide grid along x
  const core::GridSpec big{100, 100, 0.1};
  EXPECT_EQ(count(grid::dynamicMask(big, {}, {car}, cfg)), 44u * 24u);
  cfg.length_margin = cfg.width_margin = 0.0;
  EXPECT_EQ(count(grid::dynamicMask(big, {}, {car}, cfg)), 40u * 20u);
  // Slow agents and the ego are not in the mask.
  auto slow = car;
  slow.speed = 1.0;
  auto ego = car;
  ego.is_ego = true;
  EXPECT_EQ(count(grid::dynamicMask(big, {}, {slow, ego}, cfg)), 0u);
}

TEST(DynamicMask, EgoFrameAndRotation) {
  const core::GridSpec s{128, 128, 0.33};
  const core::Pose2 ego{10, 20, core::kPi / 2};  // heading north
  // A car 8 m east of the ego = 8 m to its right, heading north like the ego.
  const auto car = agent(core::AgentClass::kCar, 18, 20, core::kPi / 2, 5.0, 9);
  const auto m = grid::dynamicMask(s, ego, {car}, {});
  const auto c = s.cellOrThrow(0.1, -8.0);
  EXPECT_EQ(m[s.index(c.row, c.col)], 1);
  const auto rec = grid::agentRecords(s, ego, {car}, {});
  ASSERT_EQ(rec.size(), 1u);
  EXPECT_EQ(rec[0].id, 9u);
  EXPECT_NEAR(rec[0].x, 0.f, 1e-5f);
  EXPECT_NEAR(rec[0].y, -8.f, 1e-5f);
  EXPECT_NEAR(rec[0].yaw, 0.f, 1e-6f);
  EXPECT_FLOAT_EQ(rec[0].speed, 5.f);
  // Far agents are not recorded.
  EXPECT_TRUE(grid::agentRecords(s, ego, {agent(core::AgentClass::kCar, 500, 20, 0, 1)}, {}).empty());
}

TEST(DynamicMask, FromMovingPoints) {
  const core::GridSpec s{10, 10, 1.0};
  core::LabeledCloud c;
  core::LabeledPoint p;
  p.x = 0.5f;
  p.y = 0.5f;
  c.push_back(p);
  p.x = 3.5f;
  c.push_back(p);
  core::DynamicMaskConfig cfg;
  const auto m = grid::dynamicMaskFromPoints(s, c, {1, 0}, cfg);
  EXPECT_EQ(count(m), 9u);  // one cell dilated by one
  cfg.point_dilation = 0;
  EXPECT_EQ(count(grid::dynamicMaskFromPoints(s, c, {1, 1}, cfg)), 2u);
  EXPECT_THROW(grid::dynamicMaskFromPoints(s, c, {1}, cfg), core::Error);
}
