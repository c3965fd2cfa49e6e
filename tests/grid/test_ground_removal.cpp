#include <gtest/gtest.h>

#include "core/error.hpp"
#include "predictor/grid/ground_removal.hpp"
#include "predictor/grid/synthetic_sweep.hpp"

using namespace ogm;

namespace {
grid::GroundMetrics score(const core::LabeledCloud& c, core::GroundMethod m) {
  core::GroundRemovalConfig cfg;
  cfg.method = m;
  return grid::groundMetrics(c, grid::removeGround(c, cfg));
}
grid::SyntheticScene smallStreet() {
  grid::SyntheticScene sc = grid::syntheticStreet();
  sc.columns = 720;
  return sc;
}
}  // namespace

TEST(GroundRemoval, RegionGrowingOnAFlatStreet) {
  const core::LabeledCloud c = grid::syntheticSweep(smallStreet());
  const auto m = score(c, core::GroundMethod::kRegionGrowing);
  EXPECT_GE(m.precision(), 0.96);  // wall and pole feet within vertical_tolerance cost ~2 %
  EXPECT_GE(m.recall(), 0.98);
  EXPECT_GT(m.ignored, 0u);  // curb faces are not counted
}

TEST(GroundRemoval, FixedThresholdFailsOnARampWhereRegionGrowingHolds) {
  grid::SyntheticScene sc = smallStreet();
  sc.ramp_start = 4.0;
  sc.ramp_slope = 0.12;  // 12 % grade ahead: 2 m of rise at 20 m
  const core::LabeledCloud c = grid::syntheticSweep(sc);
  const auto rg = score(c, core::GroundMethod::kRegionGrowing);
  const auto fixed = score(c, core::GroundMethod::kFixedHeight);
  EXPECT_GE(rg.precision(), 0.95);
  EXPECT_GE(rg.recall(), 0.95);
  EXPECT_LT(fixed.recall(), 0.8);
  // In the grid's extent too.
  const core::GridSpec spec;
  core::GroundRemovalConfig cfg;
  const auto in_grid = grid::groundMetrics(c, grid::removeGround(c, cfg), &spec);
  EXPECT_GE(in_grid.recall(), 0.95);
  EXPECT_GE(in_grid.precision(), 0.95);
}

TEST(GroundRemoval, CarsAndWallsAreNotGround) {
  grid::SyntheticScene sc;
  sc.columns = 360;
  sc.boxes.push_back({8, 0, 0, 4.5, 1.8, 0.0, 1.5, static_cast<std::uint16_t>(core::FineClass::kCar), 2});
  sc.boxes.push_back({0, -12, 0, 60, 1, 0, 6, static_cast<std::uint16_t>(core::FineClass::kBuilding), 0});
  const core::LabeledCloud c = grid::syntheticSweep(sc);
  const auto g = grid::removeGround(c, core::GroundRemovalConfig{});
  std::size_t car = 0, car_ground = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.label[i] != static_cast<std::uint16_t>(core::FineClass::kCar)) continue;
    ++car;
    car_ground += g[i];
    if (g[i]) {
      EXPECT_LT(c.z[i], 0.3f);
    }  // only the lowest few centimetres may pass as ground
  }
  EXPECT_GT(car, 100u);
  EXPECT_LT(static_cast<double>(car_ground) / car, 0.2);
}

TEST(GroundRemoval, NonFiniteAndEmpty) {
  core::LabeledCloud c;
  EXPECT_TRUE(grid::removeGround(c, {}).empty());
  core::LabeledPoint p;
  p.x = std::numeric_limits<float>::quiet_NaN();
  c.push_back(p);
  p.x = 5;
  p.z = std::numeric_limits<float>::infinity();
  c.push_back(p);
  p.z = 0;
  p.label = static_cast<std::uint16_t>(core::FineClass::kRoad);
  c.push_back(p);
  const auto g = grid::removeGround(c, {});
  EXPECT_EQ(g, (std::vector<std::uint8_t>{0, 0, 1}));
  const auto m = grid::groundMetrics(c, g);
  EXPECT_EQ(m.ignored, 2u);
  EXPECT_EQ(m.tp, 1u);
}

TEST(GroundRemoval, BadParametersAreRejected) {
  core::GroundRemovalConfig bad;
  bad.ring_width = 0;
  EXPECT_THROW(grid::makeGroundRemover(bad), core::Error);
  bad = {};
  bad.sectors = 1;
  EXPECT_THROW(grid::makeGroundRemover(bad), core::Error);
}

TEST(GroundRemoval, LabelsOracleIsPerfect) {
  const core::LabeledCloud c = grid::syntheticSweep(smallStreet());
  const auto m = score(c, core::GroundMethod::kLabels);
  EXPECT_EQ(m.fp, 0u);
  EXPECT_EQ(m.fn, 0u);
}
