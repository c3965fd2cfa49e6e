#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "predictor/grid/grid_builder.hpp"
#include "predictor/grid/synthetic_sweep.hpp"

using namespace ogm;

namespace {

constexpr auto kBuilding = static_cast<std::uint16_t>(core::FineClass::kBuilding);

core::GridBuilderConfig perSweep() {
  core::GridBuilderConfig cfg;
  cfg.temporal_fusion = false;
  return cfg;
}

// Flat road everywhere and a 2.5 m high wall across the road, its face at x = 10 m.
grid::SyntheticScene wallAhead() {
  grid::SyntheticScene sc;
  sc.road_half_width = 0;
  sc.columns = 1440;
  sc.boxes.push_back({10.5, 0, 0, 1.0, 60, 0, 2.5, kBuilding, 0});
  return sc;
}

std::size_t at(const core::GridSpec& s, double x, double y) {
  const auto c = s.cellOrThrow(x, y);
  return s.index(c.row, c.col);
}

}  // namespace

TEST(GridBuilder, SingleWallAhead) {
  grid::GridBuilder b(perSweep());
  const core::LabeledCloud cloud = grid::syntheticSweep(wallAhead());
  b.addSweep(cloud, {});
  const auto& m = b.measurement();
  const auto& s = b.spec();
  // Before the wall (past the ego footprint): free.
  for (double x = 2.6; x < 9.8; x += 0.33) {
    EXPECT_FLOAT_EQ(m.free[at(s, x, 0.1)], 0.95f) << x;
    EXPECT_FLOAT_EQ(m.occ[at(s, x, 0.1)], 0.f) << x;
  }
  // The wall's face: occupied.
  for (double y = -5; y <= 5; y += 0.33) EXPECT_FLOAT_EQ(m.occ[at(s, 10.05, y)], 0.95f) << y;
  // Behind it: unknown.
  for (double x = 11.2; x < 21; x += 0.33) {
    EXPECT_FLOAT_EQ(m.occ[at(s, x, 0.1)], 0.f) << x;
    EXPECT_FLOAT_EQ(m.free[at(s, x, 0.1)], 0.f) << x;
  }
  // Behind the ego the road is seen up to the grid's edge.
  EXPECT_FLOAT_EQ(m.free[at(s, -15, 0.1)], 0.95f);
  // Ego footprint: occupied with mass 1.
  EXPECT_FLOAT_EQ(m.occ[at(s, 0.1, 0.1)], 1.f);
  EXPECT_EQ(b.smgm().ids[at(s, 0.1, 0.1)], static_cast<int>(core::SmgmClass::kEgo));
  EXPECT_EQ(b.smgm().ids[at(s, 10.05, 0.1)], static_cast<int>(core::SmgmClass::kBuilding));
  EXPECT_EQ(b.smgm().ids[at(s, 8, 0.1)], static_cast<int>(core::SmgmClass::kRoad));  // nearest ground return: 6.6 m
  EXPECT_EQ(b.smgm().ids[at(s, 15, 0.1)], 0);
  // Without temporal fusion the posterior is the measurement.
  EXPECT_EQ(b.eogm().occ, m.occ);
  EXPECT_EQ(b.eogm().free, m.free);
}

TEST(GridBuilder, TranslationShiftsTheFusedGrid) {
  core::GridBuilderConfig cfg;
  cfg.keep_conflict = true;
  grid::GridBuilder b(cfg);
  const auto& s = b.spec();
  // A lone pole 8 m ahead and 3 m left; then the ego moves 6 cells forward and the pole
  // is seen again where it now is (2 m closer): the fused grid has it in the shifted cell.
  grid::SyntheticScene sc;
  sc.road_half_width = 0;
  sc.columns = 1440;
  sc.boxes.push_back({8.1, 3.1, 0, 0.25, 0.25, 0, 2.0, static_cast<std::uint16_t>(core::FineClass::kPole), 0});
  b.addSweep(grid::syntheticSweep(sc), {50, 20, 0});
  const std::size_t before = at(s, 8.1, 3.1);
  EXPECT_FLOAT_EQ(b.eogm().occ[before], 0.95f);
  const double d = 6 * s.resolution;
  // Second sweep: nothing seen (an empty sweep is a vacuous measurement), so the fused
  // grid is exactly the shifted, aged first posterior.
  b.addSweep(core::LabeledCloud{}, {50 + d, 20, 0});
  const auto c0 = s.cellOrThrow(8.1, 3.1);
  const std::size_t after = s.index(c0.row, c0.col - 6);
  EXPECT_NEAR(b.eogm().occ[after], 0.9f * 0.95f, 1e-6f);
  EXPECT_FLOAT_EQ(b.eogm().occ[before], 0.f);  // now holds what lay 6 cells further ahead
  ASSERT_EQ(b.conflict().size(), s.cellCount());
  // A free cell of sweep 1 moved by 6 columns too.
  const auto f0 = s.cellOrThrow(5.0, 0.1);
  EXPECT_NEAR(b.eogm().free[s.index(f0.row, f0.col - 6)], 0.9f * 0.95f, 1e-6f);
}

TEST(GridBuilder, NinetyDegreeTurnRotatesTheFusedGrid) {
  grid::GridBuilder b(core::GridBuilderConfig{});
  const auto& s = b.spec();
  grid::SyntheticScene sc;
  sc.road_half_width = 0;
  sc.columns = 1440;
  sc.boxes.push_back({8.1, 0.1, 0, 0.25, 0.25, 0, 2.0, static_cast<std::uint16_t>(core::FineClass::kPole), 0});
  b.addSweep(grid::syntheticSweep(sc), {10, 10, 1.0});
  b.addSweep(core::LabeledCloud{}, {10, 10, 1.0 + core::kPi / 2});
  // The pole was ahead; after a left turn in place it is on the right (y < 0).
  EXPECT_NEAR(b.eogm().occ[at(s, 0.1, -8.1)], 0.9f * 0.95f, 1e-6f);
  EXPECT_FLOAT_EQ(b.eogm().occ[at(s, 8.1, 0.1)], 0.f);
}

TEST(GridBuilder, RepeatedSweepsAccumulateEvidence) {
  grid::GridBuilder b(core::GridBuilderConfig{});
  const core::LabeledCloud cloud = grid::syntheticSweep(wallAhead());
  for (int i = 0; i < 5; ++i) b.addSweep(cloud, {0, 0, 0});
  const std::size_t wall = at(b.spec(), 10.05, 0.1), road = at(b.spec(), 5, 0.1);
  EXPECT_GT(b.eogm().occ[wall], 0.99f);
  EXPECT_GT(b.eogm().free[road], 0.99f);
  b.reset();
  b.addSweep(cloud, {0, 0, 0});
  EXPECT_FLOAT_EQ(b.eogm().occ[wall], 0.95f);
}

TEST(GridBuilder, EmptySweepIsAllUnknownButTheEgo) {
  grid::GridBuilder b(perSweep());
  const auto& st = b.addSweep(core::LabeledCloud{}, {});
  EXPECT_EQ(st.points, 0u);
  std::size_t ego = 0;
  for (std::size_t i = 0; i < b.spec().cellCount(); ++i) {
    EXPECT_EQ(b.measurement().free[i], 0.f);
    ego += b.measurement().occ[i] == 1.f;
    EXPECT_TRUE(b.smgm().ids[i] == 0 || b.smgm().ids[i] == 10);
  }
  EXPECT_EQ(ego, st.occupied_cells);
  EXPECT_GT(ego, 50u);  // 4.5 x 1.8 m at 0.33 m
}

TEST(GridBuilder, NonFiniteAndFarPointsAreSkippedAndCounted) {
  grid::GridBuilder b(perSweep());
  core::LabeledCloud c = grid::syntheticSweep(wallAhead());
  const core::GridBuilderConfig cfg = perSweep();
  grid::GridBuilder ref(cfg);
  ref.addSweep(c, {});
  core::LabeledPoint p;
  p.x = std::numeric_limits<float>::quiet_NaN();
  c.push_back(p);
  p.x = 1;
  p.y = -std::numeric_limits<float>::infinity();
  c.push_back(p);
  p = {};
  p.x = 1e6f;  // far outside the grid, behind the wall: it bounds nothing inside
  p.label = kBuilding;
  p.z = 1.0f;
  c.push_back(p);
  p.x = 5;
  p.z = 50.f;  // above the height limit: ignored
  c.push_back(p);
  const auto& st = b.addSweep(c, {});
  EXPECT_EQ(st.non_finite, 2u);
  EXPECT_EQ(st.above_limit, 1u);
  EXPECT_GE(st.outside_grid, 1u);
  EXPECT_EQ(b.measurement().occ, ref.measurement().occ);
  EXPECT_EQ(b.measurement().free, ref.measurement().free);
  EXPECT_EQ(b.smgm().ids, ref.smgm().ids);
}

TEST(GridBuilder, OneMeasurementPerCell) {
  grid::GridBuilder b(perSweep());
  b.addSweep(grid::syntheticSweep(grid::syntheticStreet()), {});
  const auto& m = b.measurement();
  for (std::size_t i = 0; i < m.occ.size(); ++i) {
    const bool o = m.occ[i] == 0.95f || m.occ[i] == 1.f, f = m.free[i] == 0.95f, u = m.occ[i] == 0 && m.free[i] == 0;
    EXPECT_TRUE((o && m.free[i] == 0) || (f && m.occ[i] == 0) || u) << i;
  }
  EXPECT_GT(b.stats().free_cells, 3000u);
  EXPECT_GT(b.stats().occupied_cells, 300u);
}

TEST(GridBuilder, ConfigurableMassesAndHeightLimit) {
  core::GridBuilderConfig cfg = perSweep();
  cfg.mass_occupied = 0.7;
  cfg.mass_free = 0.6;
  cfg.mass_ego = 0.9;
  cfg.height_limit = 1.0;  // the wall's points above 1 m ignored, those below still occupy
  grid::GridBuilder b(cfg);
  b.addSweep(grid::syntheticSweep(wallAhead()), {});
  EXPECT_FLOAT_EQ(b.measurement().occ[at(b.spec(), 10.05, 0.1)], 0.7f);
  EXPECT_FLOAT_EQ(b.measurement().free[at(b.spec(), 5, 0.1)], 0.6f);
  EXPECT_FLOAT_EQ(b.measurement().occ[at(b.spec(), 0.1, 0.1)], 0.9f);
}

TEST(GridBuilder, BadConfigurationIsRejected) {
  core::GridBuilderConfig cfg;
  cfg.mass_free = 1.5;
  EXPECT_THROW(grid::GridBuilder{cfg}, core::Error);
  cfg = {};
  cfg.alpha = -0.1;
  EXPECT_THROW(grid::GridBuilder{cfg}, core::Error);
  cfg = {};
  cfg.grid.rows = 0;
  EXPECT_THROW(grid::GridBuilder{cfg}, core::Error);
  cfg = {};
  cfg.azimuth_bins = 2;
  EXPECT_THROW(grid::GridBuilder{cfg}, core::Error);
  cfg = {};
  cfg.height_limit = 0;
  EXPECT_THROW(grid::GridBuilder{cfg}, core::Error);
}

TEST(GridBuilder, BuildFrameFillsMaskAndAgents) {
  grid::GridBuilder b(core::GridBuilderConfig{});
  core::WorldState ws;
  ws.step = 7;
  ws.ego = {100, 200, core::kPi / 2};
  core::Agent ego;
  ego.is_ego = true;
  ego.instance = 1;
  ego.x = 100;
  ego.y = 200;
  ego.yaw = core::kPi / 2;
  ego.length = 5.0;
  ego.width = 2.0;
  core::Agent car;
  car.instance = 5;
  car.x = 100;
  car.y = 210;  // 10 m ahead of the ego (heading north)
  car.yaw = core::kPi / 2;
  car.speed = 10;
  ws.agents = {ego, car};
  const core::Frame f = grid::buildFrame(b, core::LabeledCloud{}, ws);
  EXPECT_EQ(f.step, 7);
  ASSERT_EQ(f.agents.size(), 1u);
  EXPECT_EQ(f.agents[0].id, 5u);
  EXPECT_NEAR(f.agents[0].x, 10.f, 1e-4f);
  EXPECT_NEAR(f.agents[0].y, 0.f, 1e-4f);
  EXPECT_NEAR(f.agents[0].yaw, 0.f, 1e-6f);
  EXPECT_EQ(f.dynamic_mask[at(b.spec(), 10.1, 0.1)], 1);
  EXPECT_EQ(f.dynamic_mask[at(b.spec(), 0.1, 0.1)], 0);  // the ego is never dynamic
  EXPECT_EQ(b.config().ego_length, 5.0);
  EXPECT_FLOAT_EQ(f.eogm.occ[at(b.spec(), 2.3, 0.1)], 1.f);  // 5 m footprint
}

// SMGM counts beyond 8 bits (the builder keeps the low byte per cell and id and carries
// into 32-bit counts): 600 vegetation against 400 building points in one cell, in runs
// and interleaved, must give vegetation; the next sweep starts from zero counts.
TEST(GridBuilder, SmgmCountsCarryPastAByteAndReset) {
  const auto veg = static_cast<std::uint16_t>(core::FineClass::kVegetation);
  auto point = [](float x, std::uint16_t label) {
    core::LabeledPoint p;
    p.x = x;
    p.y = 5.0f;
    p.z = 1.0f;
    p.label = label;
    return p;
  };
  core::LabeledCloud runs, mixed, few;
  for (int i = 0; i < 600; ++i) runs.push_back(point(5.0f, veg));
  for (int i = 0; i < 400; ++i) runs.push_back(point(5.0f, kBuilding));
  for (int i = 0; i < 1000; ++i) mixed.push_back(point(5.0f, i % 5 < 3 ? veg : kBuilding));
  for (int i = 0; i < 3; ++i) few.push_back(point(5.0f, kBuilding));
  grid::GridBuilder b(perSweep());
  const std::size_t cell = at(b.spec(), 5.0, 5.0);
  const auto veg_id = static_cast<std::uint8_t>(core::SmgmClass::kVegetation);
  const auto building_id = static_cast<std::uint8_t>(core::SmgmClass::kBuilding);
  b.addSweep(runs, {});
  EXPECT_EQ(b.smgm().ids[cell], veg_id);
  b.addSweep(mixed, {});
  EXPECT_EQ(b.smgm().ids[cell], veg_id);
  b.addSweep(few, {});
  EXPECT_EQ(b.smgm().ids[cell], building_id);
}
