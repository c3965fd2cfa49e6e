// Persistence and constant-velocity baselines.
#include <gtest/gtest.h>

#include <vector>

#include "core/error.hpp"
#include "eval/baselines.hpp"

namespace {
constexpr int kN = 48;
// 5 observed frames: free background, a 6 x 6 occupied block moving +2 columns per frame.
std::vector<float> movingBlock(int speed_cols) {
  const std::size_t cells = kN * kN;
  std::vector<float> obs(5 * 2 * cells, 0.f);
  for (int t = 0; t < 5; ++t) {
    float* occ = obs.data() + t * 2 * cells;
    float* fre = occ + cells;
    for (int r = 0; r < kN; ++r)
      for (int c = 0; c < kN; ++c) {
        const bool in = r >= 20 && r < 26 && c >= 8 + speed_cols * t && c < 14 + speed_cols * t;
        occ[r * kN + c] = in ? 0.95f : 0.f;
        fre[r * kN + c] = in ? 0.f : 0.95f;
      }
  }
  return obs;
}
// m(O)-weighted centroid column of one predicted frame
double centroidCol(const std::vector<float>& pred, int step) {
  const std::size_t cells = kN * kN;
  const float* occ = pred.data() + step * 2 * cells;
  double w = 0, s = 0;
  for (int r = 0; r < kN; ++r)
    for (int c = 0; c < kN; ++c) {
      w += occ[r * kN + c];
      s += occ[r * kN + c] * c;
    }
  return s / w;
}
}  // namespace

TEST(Baselines, PersistenceRepeatsTheLastObservedFrame) {
  const auto obs = movingBlock(2);
  const auto pred = ogm::eval::persistenceBaseline(obs.data(), 5, kN, kN, 15);
  ASSERT_EQ(pred.size(), 15u * 2 * kN * kN);
  const std::size_t frame = 2 * kN * kN;
  for (int k = 0; k < 15; ++k)
    EXPECT_TRUE(std::equal(pred.begin() + k * frame, pred.begin() + (k + 1) * frame, obs.begin() + 4 * frame)) << k;
  EXPECT_THROW(ogm::eval::persistenceBaseline(obs.data(), 0, kN, kN), ogm::core::Error);
}

TEST(Baselines, ConstantVelocityMovesABlockOnAndKeepsMassesValid) {
  const auto obs = movingBlock(2);
  const auto pred = ogm::eval::constantVelocityBaseline(obs.data(), 5, kN, kN, 6);
  const double last = 10.5 + 2 * 4;  // centroid column of the last observed block
  EXPECT_NEAR(centroidCol(pred, 0), last + 2, 1.0);
  EXPECT_NEAR(centroidCol(pred, 2), last + 6, 1.5);
  const std::size_t cells = kN * kN;
  for (std::size_t i = 0; i < cells * 6; ++i) {
    const std::size_t k = i / cells, j = i % cells;
    const float o = pred[k * 2 * cells + j], f = pred[k * 2 * cells + cells + j];
    ASSERT_GE(o, 0.f);
    ASSERT_GE(f, 0.f);
    ASSERT_LE(o + f, 1.f + 1e-5f);
  }
  // a static scene stays where it is
  const auto still = movingBlock(0);
  const auto sp = ogm::eval::constantVelocityBaseline(still.data(), 5, kN, kN, 3);
  EXPECT_NEAR(centroidCol(sp, 2), 10.5, 0.25);
  EXPECT_THROW(ogm::eval::constantVelocityBaseline(obs.data(), 1, kN, kN), ogm::core::Error);
}
