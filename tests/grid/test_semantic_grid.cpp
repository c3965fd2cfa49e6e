#include <gtest/gtest.h>

#include "core/labels.hpp"
#include "predictor/grid/grid_builder.hpp"
#include "predictor/grid/semantic_grid.hpp"

using namespace ogm;

namespace {
std::uint8_t cellOf(std::initializer_list<std::pair<core::SmgmClass, std::uint32_t>> pts) {
  std::uint32_t counts[core::kNumSmgmClasses] = {};
  for (auto [c, n] : pts) counts[static_cast<int>(c)] += n;
  return grid::resolveCell(counts);
}
constexpr auto id = [](core::SmgmClass c) { return static_cast<std::uint8_t>(c); };
}  // namespace

TEST(SemanticGrid, PriorityRule) {
  using C = core::SmgmClass;
  EXPECT_EQ(cellOf({}), 0);
  // Movable agents over static structure over ground, whatever the counts.
  EXPECT_EQ(cellOf({{C::kRoad, 50}, {C::kPedestrian, 1}}), id(C::kPedestrian));
  EXPECT_EQ(cellOf({{C::kBuilding, 30}, {C::kCar, 2}, {C::kRoad, 100}}), id(C::kCar));
  EXPECT_EQ(cellOf({{C::kRoad, 30}, {C::kVegetation, 1}}), id(C::kVegetation));
  // Then majority within the winning tier, ties to the lower id.
  EXPECT_EQ(cellOf({{C::kCar, 2}, {C::kOtherVehicle, 5}}), id(C::kOtherVehicle));
  EXPECT_EQ(cellOf({{C::kRoad, 3}, {C::kUndrivable, 3}}), id(C::kRoad));
  EXPECT_EQ(cellOf({{C::kBuilding, 3}, {C::kOthers, 4}}), id(C::kOthers));
  // Ego above all.
  EXPECT_EQ(cellOf({{C::kCar, 9}, {C::kEgo, 1}}), id(C::kEgo));
  EXPECT_EQ(grid::smgmTier(0), 0);
}

TEST(SemanticGrid, LookupCoversEveryFineClassAndUnknownIds) {
  const auto& lut = grid::smgmLookup();
  for (int f = 0; f < core::kNumFineClasses; ++f) EXPECT_EQ(lut[f], id(core::toSmgm(static_cast<core::FineClass>(f))));
  EXPECT_EQ(lut[999], id(core::SmgmClass::kOthers));
}

TEST(SemanticGrid, BuilderAppliesTheRuleToPoints) {
  core::GridBuilderConfig cfg;
  cfg.temporal_fusion = false;
  cfg.smgm_ego_footprint = false;
  grid::GridBuilder b(cfg);
  core::LabeledCloud c;
  auto add = [&](float x, float y, float z, core::FineClass f) {
    core::LabeledPoint p;
    p.x = x;
    p.y = y;
    p.z = z;
    p.label = static_cast<std::uint16_t>(f);
    c.push_back(p);
  };
  // Cell A: road x3 + one car point; cell B: sidewalk + curb (both undrivable) + road.
  for (int i = 0; i < 3; ++i) add(5.05f, 0.05f, 0.f, core::FineClass::kRoad);
  add(5.1f, 0.1f, 0.8f, core::FineClass::kCar);
  add(-3.05f, 4.05f, 0.15f, core::FineClass::kSidewalk);
  add(-3.1f, 4.1f, 0.05f, core::FineClass::kCurb);
  add(-3.1f, 4.1f, 0.f, core::FineClass::kLaneMarker);
  add(-3.1f, 4.1f, 9.f, core::FineClass::kVegetation);  // above the height limit: ignored
  b.addSweep(c, {});
  const auto& s = b.spec();
  auto at = [&](double x, double y) {
    const auto cc = s.cellOrThrow(x, y);
    return b.smgm().ids[s.index(cc.row, cc.col)];
  };
  EXPECT_EQ(at(5.05, 0.05), id(core::SmgmClass::kCar));
  EXPECT_EQ(at(-3.05, 4.05), id(core::SmgmClass::kUndrivable));
  EXPECT_EQ(at(0, 0), 0);  // no ego footprint labelling in this config
  EXPECT_EQ(at(10, 10), 0);
}

TEST(SemanticGrid, EveryLabelVariantRemapsTheBuiltGrid) {
  core::GridBuilderConfig cfg;
  cfg.temporal_fusion = false;
  grid::GridBuilder b(cfg);
  core::LabeledCloud c;
  for (int f = 0; f < core::kNumFineClasses; ++f) {
    core::LabeledPoint p;
    p.x = 3.0f + 0.5f * f;
    p.y = 5.0f;
    p.z = 0.5f;
    p.label = static_cast<std::uint16_t>(f);
    c.push_back(p);
  }
  b.addSweep(c, {});
  // Grids always hold the 12 ids; variants are remaps whose range is their class count.
  for (auto v :
       {core::LabelVariant::kFull, core::LabelVariant::kFour, core::LabelVariant::kSix, core::LabelVariant::kBinary}) {
    const auto t = core::remapTable(v);
    std::vector<int> seen(static_cast<std::size_t>(core::numClasses(v)), 0);
    for (auto i : b.smgm().ids) {
      ASSERT_LT(i, core::kNumSmgmClasses);
      const int r = t[i];
      ASSERT_LT(r, core::numClasses(v)) << core::variantName(v);
      ++seen[static_cast<std::size_t>(r)];
      if (i == 0) {
        EXPECT_EQ(r, 0);
      }
    }
    for (std::size_t k = 0; k < seen.size(); ++k) EXPECT_GT(seen[k], 0) << core::variantName(v) << " id " << k;
  }
  // Ego goes to others in every reduced variant.
  EXPECT_EQ(core::remap(10, core::LabelVariant::kFour), 4);
  EXPECT_EQ(core::remap(10, core::LabelVariant::kSix), 6);
  EXPECT_EQ(core::remap(10, core::LabelVariant::kBinary), 2);
}

// resolveCell (table-driven tiers) against the rule written out with smgmTier, on
// random counts: few classes per cell, small and large (> 255, > 65535) counts.
TEST(SemanticGrid, ResolveCellMatchesTierRule) {
  std::uint64_t state = 12345;
  auto next = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return static_cast<std::uint32_t>(state >> 33);
  };
  for (int trial = 0; trial < 20000; ++trial) {
    std::uint32_t counts[core::kNumSmgmClasses] = {};
    const int present = static_cast<int>(next() % 5);
    for (int k = 0; k < present; ++k) {
      const std::uint32_t scale = (next() % 3 == 0) ? 70000u : (next() % 2 ? 300u : 4u);
      counts[1 + next() % (core::kNumSmgmClasses - 1)] += next() % scale;
    }
    std::uint8_t want = 0;
    int want_tier = 0;
    std::uint32_t want_count = 0;
    for (int c = 1; c < core::kNumSmgmClasses; ++c) {
      if (!counts[c]) continue;
      const int t = grid::smgmTier(static_cast<std::uint8_t>(c));
      if (t > want_tier || (t == want_tier && counts[c] > want_count)) {
        want = static_cast<std::uint8_t>(c);
        want_tier = t;
        want_count = counts[c];
      }
    }
    ASSERT_EQ(grid::resolveCell(counts), want) << "trial " << trial;
  }
}
