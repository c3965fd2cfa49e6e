#include <gtest/gtest.h>

#include "core/error.hpp"
#include "predictor/grid/segmentation_noise.hpp"
#include "predictor/grid/semantic_grid.hpp"
#include "predictor/grid/synthetic_sweep.hpp"

using namespace ogm;

namespace {
core::LabeledCloud street() {
  grid::SyntheticScene sc = grid::syntheticStreet();
  sc.columns = 360;
  return grid::syntheticSweep(sc);
}
}  // namespace

TEST(SegmentationNoise, OffByDefault) {
  const core::LabeledCloud c = street();
  std::vector<std::uint8_t> ids = grid::pointSmgmIds(c);
  const auto truth = ids;
  core::SegmentationNoiseConfig cfg;
  cfg.flip_probability = 0.5;
  grid::applySegmentationNoise(c, cfg, 0, ids);
  EXPECT_EQ(ids, truth);
  EXPECT_DOUBLE_EQ(grid::pointMiou(truth, ids), 1.0);
}

TEST(SegmentationNoise, FlipRateAndDeterminism) {
  const core::LabeledCloud c = street();
  const auto truth = grid::pointSmgmIds(c);
  core::SegmentationNoiseConfig cfg;
  cfg.enabled = true;
  cfg.flip_probability = 0.2;
  auto a = truth, b = truth, d = truth;
  grid::applySegmentationNoise(c, cfg, 3, a);
  grid::applySegmentationNoise(c, cfg, 3, b);
  grid::applySegmentationNoise(c, cfg, 4, d);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, d);
  std::size_t flipped = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    flipped += a[i] != truth[i];
    EXPECT_GE(a[i], 1);
    EXPECT_LT(a[i], 12);
  }
  EXPECT_NEAR(static_cast<double>(flipped) / a.size(), 0.2, 0.02);
  EXPECT_LT(grid::pointMiou(truth, a), 0.9);
}

TEST(SegmentationNoise, ConfusionMatrixAndBoundaries) {
  const core::LabeledCloud c = street();
  const auto truth = grid::pointSmgmIds(c);
  core::SegmentationNoiseConfig cfg;
  cfg.enabled = true;
  // Every car reported as other vehicle, the rest exact.
  cfg.confusion.assign(144, 0.0);
  for (int i = 0; i < 12; ++i) cfg.confusion[static_cast<std::size_t>(i * 12 + i)] = 1.0;
  cfg.confusion[1 * 12 + 1] = 0.0;
  cfg.confusion[1 * 12 + 2] = 1.0;
  auto ids = truth;
  grid::applySegmentationNoise(c, cfg, 0, ids);
  for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ids[i], truth[i] == 1 ? 2 : truth[i]);
  // Boundary errors only touch points next to another label.
  core::SegmentationNoiseConfig bnd;
  bnd.enabled = true;
  bnd.boundary_probability = 1.0;
  bnd.boundary_radius = 1.0;
  ids = truth;
  grid::applySegmentationNoise(c, bnd, 0, ids);
  std::size_t changed = 0;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (ids[i] == truth[i]) continue;
    ++changed;
    const bool next_to = (i > 0 && truth[i - 1] == ids[i]) || (i + 1 < ids.size() && truth[i + 1] == ids[i]);
    EXPECT_TRUE(next_to) << i;
  }
  EXPECT_GT(changed, 0u);
  EXPECT_LT(changed, ids.size() / 10);
}

TEST(SegmentationNoise, CalibratesToATargetMiou) {
  const std::vector<core::LabeledCloud> clouds{street()};
  double achieved = 0;
  core::SegmentationNoiseConfig base;
  const auto cfg = grid::calibrateNoise(clouds, base, 0.7, &achieved);
  EXPECT_NEAR(achieved, 0.7, 0.01);
  EXPECT_NEAR(grid::segmentationMiou(clouds, cfg), achieved, 1e-12);
  EXPECT_TRUE(cfg.enabled);
  EXPECT_GT(cfg.flip_probability, 0.0);
  EXPECT_THROW(grid::calibrateNoise(clouds, base, 1.5), core::Error);
}

TEST(SegmentationNoise, Validation) {
  core::SegmentationNoiseConfig cfg;
  cfg.flip_probability = 2;
  EXPECT_THROW(grid::validateNoise(cfg), core::Error);
  cfg = {};
  cfg.confusion.assign(10, 0.1);
  EXPECT_THROW(grid::validateNoise(cfg), core::Error);
  cfg.confusion.assign(144, 0.5);
  EXPECT_THROW(grid::validateNoise(cfg), core::Error);
}
