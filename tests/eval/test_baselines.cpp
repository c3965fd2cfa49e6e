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

// ---- ego-motion persistence and oracle motion --------------------------------------
namespace {
ogm::core::GridSpec grid48() {
  ogm::core::GridSpec g;
  g.rows = g.cols = kN;
  g.resolution = 0.5;
  return g;
}
// poses of `frames` frames driving +x (east, yaw 0) at `cells_per_frame` cells a frame
std::vector<double> drivingEast(int frames, double cells_per_frame, double res) {
  std::vector<double> p;
  for (int t = 0; t < frames; ++t) p.insert(p.end(), {100.0 + t * cells_per_frame * res, 50.0, 0.0});
  return p;
}
}  // namespace

TEST(Baselines, EgoMotionPersistenceIsPersistenceForAStillEgo) {
  const auto obs = movingBlock(2);
  const std::vector<double> still(5 * 3, 1.0);
  const auto a = ogm::eval::egoMotionPersistenceBaseline(obs.data(), still.data(), 5, grid48(), 15);
  const auto b = ogm::eval::persistenceBaseline(obs.data(), 5, kN, kN, 15);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-5) << i;
}

TEST(Baselines, EgoMotionPersistenceShiftsByTheExtrapolatedEgoMotion) {
  // the ego drives forward (+column) one cell a frame: step k sees the last grid k
  // columns to the left, and the k columns entering at the front are unknown
  const auto obs = movingBlock(0);
  const auto g = grid48();
  const auto poses = drivingEast(5, 1.0, g.resolution);
  const auto pred = ogm::eval::egoMotionPersistenceBaseline(obs.data(), poses.data(), 5, g, 15);
  const std::size_t cells = kN * kN;
  const float* last = obs.data() + 4 * 2 * cells;
  for (int k = 1; k <= 15; k += 7) {
    const float* f = pred.data() + (k - 1) * 2 * cells;
    for (int r = 0; r < kN; ++r)
      for (int c = 0; c < kN; ++c) {
        const std::size_t i = static_cast<std::size_t>(r * kN + c);
        if (c + k < kN) {
          ASSERT_NEAR(f[i], last[r * kN + c + k], 1e-4) << k << " " << r << " " << c;
          ASSERT_NEAR(f[cells + i], last[cells + r * kN + c + k], 1e-4);
        } else {
          ASSERT_EQ(f[i], 0.0f);
          ASSERT_EQ(f[cells + i], 0.0f);
        }
      }
  }
  // a turning ego keeps the masses valid
  auto turning = poses;
  for (int t = 0; t < 5; ++t) turning[static_cast<std::size_t>(3 * t + 2)] = 0.05 * t;
  const auto tp = ogm::eval::egoMotionPersistenceBaseline(obs.data(), turning.data(), 5, g, 15);
  for (std::size_t i = 0; i < cells; ++i)
    ASSERT_LE(tp[14 * 2 * cells + i] + tp[14 * 2 * cells + cells + i], 1.0f + 1e-5f);
  std::vector<double> bad = poses;
  bad[4] = std::nan("");
  EXPECT_THROW(ogm::eval::egoMotionPersistenceBaseline(obs.data(), bad.data(), 5, g, 15), ogm::core::Error);
  EXPECT_THROW(ogm::eval::egoMotionPersistenceBaseline(obs.data(), poses.data(), 1, g, 15), ogm::core::Error);
}

TEST(Baselines, OracleMotionMovesAgentsWithTheirTrueBoxes) {
  // a still ego; the block (6 x 6 cells at rows 20-25, cols 8-13 in the last frame) is an
  // agent that moves +2 cells (1 m) a frame along +x in its true future boxes
  const auto obs = movingBlock(0);
  const auto g = grid48();
  const int T = 20, M = 2;
  std::vector<double> poses(T * 3, 0.0);
  std::vector<float> agents(static_cast<std::size_t>(T * M * 8), 0.0f);
  std::vector<std::uint8_t> valid(static_cast<std::size_t>(T * M), 0);
  // cell (r, c) centre: x = (c - 24 + 0.5) * 0.5, y = (24 - r - 0.5) * 0.5
  const float cx = (11.0f - 24.0f) * 0.5f, cy = (24.0f - 23.0f) * 0.5f;  // centre of cols 8-13, rows 20-25
  for (int t = 0; t < T; ++t) {
    const float dx = t >= 4 ? static_cast<float>(t - 4) * 1.0f : 0.0f;
    float* row = agents.data() + static_cast<std::size_t>(t * M) * 8;
    const float a[8] = {7, 1, cx + dx, cy, 0.0f, 3.0f, 3.0f, 10.0f};
    std::copy(a, a + 8, row);
    valid[static_cast<std::size_t>(t * M)] = 1;
  }
  ogm::eval::OracleInput in{poses.data(), agents.data(), valid.data(), M};
  const auto pred = ogm::eval::oracleMotionBaseline(obs.data(), 5, in, g, 15, 0.0f);
  const std::size_t cells = kN * kN;
  for (int k = 1; k <= 15; k += 4) {
    const float* f = pred.data() + (k - 1) * 2 * cells;
    const int shift = 2 * k;
    for (int r = 20; r < 26; ++r) {
      for (int c = 8 + shift; c < 14 + shift && c < kN; ++c) EXPECT_NEAR(f[r * kN + c], 0.95f, 1e-4) << k << " " << c;
      for (int c = 8; c < std::min(8 + shift, 14); ++c) {  // left behind: unseen
        EXPECT_EQ(f[r * kN + c], 0.0f) << k << " " << c;
        EXPECT_EQ(f[cells + r * kN + c], 0.0f);
      }
    }
    EXPECT_NEAR(f[5 * kN + 5], 0.0f, 1e-6);  // the static world stays
    EXPECT_NEAR(f[cells + 5 * kN + 5], 0.95f, 1e-5);
  }
}
