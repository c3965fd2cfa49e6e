// Image similarity (PAPER.md): hand-computed frames, the missing-class quirk, and the
// fast distance-transform version against brute force.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "eval/metrics.hpp"

using ogm::eval::imageSimilarity;
using ogm::eval::imageSimilarityBruteForce;

TEST(ImageSimilarity, HandComputedRow) {
  // 1 x 4: gt = occ, unk, free, free; pred = free, occ, unk, free.
  const std::vector<float> gt = {0.9f, 0.5f, 0.1f, 0.1f}, pred = {0.1f, 0.9f, 0.5f, 0.1f};
  const auto is = imageSimilarity(gt.data(), pred.data(), 1, 4);
  EXPECT_DOUBLE_EQ(is.gt_to_pred[0], 1.0);
  EXPECT_DOUBLE_EQ(is.pred_to_gt[0], 1.0);
  EXPECT_DOUBLE_EQ(is.gt_to_pred[1], 1.0);
  EXPECT_DOUBLE_EQ(is.pred_to_gt[1], 1.0);
  EXPECT_DOUBLE_EQ(is.gt_to_pred[2], 0.5);  // cells 2, 3 -> 1, 0
  EXPECT_DOUBLE_EQ(is.pred_to_gt[2], 1.0);  // cells 0, 3 -> 2, 0
  EXPECT_DOUBLE_EQ(is.total, 5.5);
}

TEST(ImageSimilarity, MissingClassCostsHPlusWEachDirection) {
  // 2 x 3, H + W = 5. Both maps all free: occupied and unknown missing from both -> 2 (H+W) each.
  std::vector<float> gt(6, 0.1f), pred(6, 0.1f);
  auto is = imageSimilarity(gt.data(), pred.data(), 2, 3);
  EXPECT_DOUBLE_EQ(is.gt_to_pred[0], 5.0);
  EXPECT_DOUBLE_EQ(is.pred_to_gt[0], 5.0);
  EXPECT_DOUBLE_EQ(is.total, 20.0);
  // absent from both maps is not "missing in the prediction"
  EXPECT_FALSE(is.missing_in_pred[0] || is.missing_in_pred[1] || is.missing_in_pred[2]);
  // One occupied cell in the prediction only: occupied still missing from gt -> 10; the
  // gt free cell under it is 1 cell from the nearest predicted free cell -> 1/6.
  pred[4] = 0.95f;
  is = imageSimilarity(gt.data(), pred.data(), 2, 3);
  EXPECT_DOUBLE_EQ(is.gt_to_pred[0], 5.0);
  EXPECT_DOUBLE_EQ(is.pred_to_gt[0], 5.0);
  EXPECT_NEAR(is.gt_to_pred[2], 1.0 / 6.0, 1e-12);
  EXPECT_DOUBLE_EQ(is.pred_to_gt[2], 0.0);
  EXPECT_NEAR(is.total, 20.0 + 1.0 / 6.0, 1e-12);
}

TEST(ImageSimilarity, ThresholdsAreInclusiveAsDefined) {
  // p = 0.85 is occupied, p = 0.20 is unknown, p just below 0.20 is free.
  const std::vector<float> a = {0.85f, 0.20f, 0.199f}, b = {0.85f, 0.20f, 0.199f};
  const auto is = imageSimilarity(a.data(), b.data(), 1, 3);
  EXPECT_DOUBLE_EQ(is.total, 0.0);
  const std::vector<float> c = {0.849f, 0.20f, 0.199f};  // occupied now missing from c
  EXPECT_DOUBLE_EQ(imageSimilarity(a.data(), c.data(), 1, 3).gt_to_pred[0], 4.0);
  const auto hedged = imageSimilarity(a.data(), c.data(), 1, 3);
  EXPECT_TRUE(hedged.missing_in_pred[0]);
  EXPECT_FALSE(hedged.missing_in_pred[1]);
  EXPECT_FALSE(hedged.missing_in_pred[2]);
  EXPECT_FALSE(imageSimilarity(c.data(), a.data(), 1, 3).missing_in_pred[0]);  // pred has more, gt lacks
}

TEST(ImageSimilarity, IdenticalMapsWithAllClassesScoreZero) {
  const std::vector<float> a = {0.9f, 0.5f, 0.1f, 0.1f};
  EXPECT_DOUBLE_EQ(imageSimilarity(a.data(), a.data(), 2, 2).total, 0.0);
}

TEST(ImageSimilarity, DistanceTransformMatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  for (int trial = 0; trial < 20; ++trial) {
    const int rows = 5 + trial % 7, cols = 9 + trial % 5;
    std::vector<float> gt(rows * cols), pred(rows * cols);
    // sparse occupied blobs on free/unknown background, so distances are non-trivial
    for (auto& v : gt) v = u(rng) < 0.1f ? 0.95f : (u(rng) < 0.6f ? 0.05f : 0.5f);
    for (auto& v : pred) v = u(rng) < 0.05f ? 0.9f : (u(rng) < 0.5f ? 0.1f : 0.5f);
    if (trial == 3) std::fill(pred.begin(), pred.end(), 0.5f);  // two classes missing
    const auto fast = imageSimilarity(gt.data(), pred.data(), rows, cols);
    const auto ref = imageSimilarityBruteForce(gt.data(), pred.data(), rows, cols);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(fast.gt_to_pred[c], ref.gt_to_pred[c], 1e-9) << trial << " class " << c;
      EXPECT_NEAR(fast.pred_to_gt[c], ref.pred_to_gt[c], 1e-9) << trial << " class " << c;
      EXPECT_EQ(fast.missing_in_pred[c], ref.missing_in_pred[c]) << trial << " class " << c;
    }
    EXPECT_NEAR(fast.total, ref.total, 1e-9);
  }
}
