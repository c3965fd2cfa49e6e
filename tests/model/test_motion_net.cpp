// The motion-aware models (ours-motion, prednet-motion; predictor/model/motion_net.hpp):
// the untrained model is its non-learned prior, the ego-motion step, valid masses,
// learning a moving object, the ablation switches, checkpoints.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "io/model_yaml.hpp"
#include "predictor/model/model.hpp"
#include "predictor/model/persist.hpp"
#include "tests/model/synthetic.hpp"

using namespace ogm;
using model::Model;
using model::ModelType;
using model::Stage;

namespace {

core::ModelConfig motionConfig() {
  auto c = io::loadModelConfig(std::filesystem::path(OGM_SOURCE_DIR) / "predictor/configs/tiny.yaml");
  c.train.stage1.lr = 3e-3;
  return c;
}

/// Synthetic batch with the ego still at a world pose (so poses are present).
model::Batch batch(std::size_t n, int size, std::uint64_t seed) {
  model::Batch b = test::syntheticModelBatch(n, size, seed);
  b.ego_pose.assign(static_cast<std::size_t>(b.n) * b.frames * 3, 0.0);
  for (std::size_t i = 0; i < b.ego_pose.size(); i += 3) b.ego_pose[i] = 10.0;
  b.resolution = 0.33;
  return b;
}

std::size_t cellsOf(const model::Batch& b) { return static_cast<std::size_t>(b.rows) * b.cols; }

}  // namespace

TEST(MotionNet, UntrainedModelIsPersistenceForAStillEgo) {
  for (ModelType t : {ModelType::kOursMotion, ModelType::kPrednetMotion}) {
    Model m(t, motionConfig(), 12);
    const model::Batch b = batch(2, 32, 3);
    const model::Forecast f = m.predict(b);
    ASSERT_EQ(f.frames, 15);
    EXPECT_TRUE(f.smgm.empty());
    const std::size_t C = cellsOf(b), T = static_cast<std::size_t>(b.frames);
    for (int s = 0; s < b.n; ++s) {
      const float* last = b.eogm.data() + (static_cast<std::size_t>(s) * T + 4) * 2 * C;
      for (int k = 0; k < 15; ++k) {
        const float* p = f.eogm.data() + (static_cast<std::size_t>(s) * 15 + static_cast<std::size_t>(k)) * 2 * C;
        for (std::size_t i = 0; i < 2 * C; ++i) ASSERT_NEAR(p[i], last[i], 2e-3) << model::modelTypeName(t) << " " << i;
      }
    }
  }
}

TEST(MotionNet, UntrainedModelCarriesTheGridByTheExtrapolatedEgoMotion) {
  // the ego drives forward (+x = +column) one cell a frame: forecast step k is the last
  // grid k columns to the left; the columns entering at the front continue the edge
  Model m(ModelType::kOursMotion, motionConfig(), 12);
  model::Batch b = batch(1, 32, 5);
  for (int t = 0; t < b.frames; ++t) b.ego_pose[static_cast<std::size_t>(3 * t)] = 10.0 + 0.33 * t;
  const model::Forecast f = m.predict(b);
  const int N = 32;
  const std::size_t C = cellsOf(b);
  const float* last = b.eogm.data() + 4 * 2 * C;
  for (int k = 1; k <= 15; k += 7) {
    const float* p = f.eogm.data() + static_cast<std::size_t>(k - 1) * 2 * C;
    for (int ch = 0; ch < 2; ++ch)
      for (int r = 0; r < N; ++r)
        for (int c = 0; c < N; ++c) {
          const float want =
              last[static_cast<std::size_t>(ch) * C + static_cast<std::size_t>(r * N + std::min(c + k, N - 1))];
          ASSERT_NEAR(p[static_cast<std::size_t>(ch) * C + static_cast<std::size_t>(r * N + c)], want, 2e-3)
              << k << " " << r << " " << c;
        }
  }
  // observed poses only: changing the future poses changes nothing
  model::Batch b2 = b;
  for (int t = 5; t < b.frames; ++t) b2.ego_pose[static_cast<std::size_t>(3 * t + 1)] += 7.0;
  EXPECT_EQ(m.predict(b2).eogm, f.eogm);
}

TEST(MotionNet, LearnsAMovingObjectAndKeepsValidMasses) {
  // the synthetic cars move along the road; a few steps must beat the untrained
  // (persistence) forecast on the training loss, and every output is a valid mass pair
  auto cfg = motionConfig();
  Model m(ModelType::kOursMotion, cfg, 12);
  const model::Batch b = batch(4, 32, 11);
  const double before = m.loss(b, Stage::kNextFrame);
  double after = before;
  for (int i = 0; i < 60; ++i) after = m.trainStep(b, Stage::kNextFrame);
  after = m.loss(b, Stage::kNextFrame);
  EXPECT_LT(after, 0.8 * before) << before << " -> " << after;
  const model::Forecast f = m.predict(b);
  const std::size_t C = cellsOf(b);
  for (std::size_t fr = 0; fr < f.eogm.size() / (2 * C); ++fr)
    for (std::size_t i = 0; i < C; ++i) {
      const float o = f.eogm[fr * 2 * C + i], e = f.eogm[fr * 2 * C + C + i];
      ASSERT_GE(o, 0.0f);
      ASSERT_GE(e, 0.0f);
      ASSERT_LE(o + e, 1.0f + 1e-5f);
    }
}

TEST(MotionNet, SemanticInputAndAblationSwitches) {
  auto cfg = motionConfig();
  Model ours(ModelType::kOursMotion, cfg, 12), plain(ModelType::kPrednetMotion, cfg, 12);
  EXPECT_TRUE(ours.hasSemantics());
  EXPECT_FALSE(ours.forecastsSemantics());
  EXPECT_FALSE(plain.hasSemantics());
  EXPECT_EQ(plain.numClasses(), 0);
  EXPECT_GT(ours.parameterCount(), plain.parameterCount());
  EXPECT_GT(ours.inferenceFlops(128, 128), plain.inferenceFlops(128, 128));
  auto noflow = cfg;
  noflow.motion.flow = false;
  EXPECT_LT(Model(ModelType::kOursMotion, noflow, 12).parameterCount(), ours.parameterCount());
  // without the ego-motion step the forecast ignores the poses
  auto noego = cfg;
  noego.motion.ego_motion = false;
  Model ne(ModelType::kOursMotion, noego, 12);
  model::Batch b = batch(1, 32, 5);
  model::Batch moved = b;
  for (int t = 0; t < b.frames; ++t) moved.ego_pose[static_cast<std::size_t>(3 * t)] += 0.5 * t;
  EXPECT_EQ(ne.predict(b).eogm, ne.predict(moved).eogm);
  EXPECT_NE(ours.predict(b).eogm, ours.predict(moved).eogm);
  // L1 loss option trains too
  auto l1 = cfg;
  l1.motion.loss = "l1";
  Model ml(ModelType::kOursMotion, l1, 12);
  EXPECT_GT(ml.loss(batch(2, 32, 9), Stage::kNextFrame), 0.0);
  // a grid the U-Net cannot pool, missing poses
  EXPECT_THROW(ours.checkGrid(34, 34), core::Error);  // 3 levels: sides divisible by 4
  model::Batch nopose = b;
  nopose.ego_pose.clear();
  EXPECT_THROW(ours.predict(nopose), core::Error);
}

TEST(MotionNet, ConfigAndCheckpointRoundTrip) {
  auto cfg = motionConfig();
  cfg.motion.dynamic_weight = 2.5f;
  cfg.train.grad_clip = 0.5;
  const auto back = io::modelConfigFromJson(io::toJson(cfg));
  EXPECT_EQ(back.motion.channels, cfg.motion.channels);
  EXPECT_EQ(back.motion.dynamic_weight, 2.5f);
  EXPECT_EQ(back.train.grad_clip, 0.5);
  auto bad = cfg;
  bad.motion.loss = "huber";
  EXPECT_THROW(io::validateModelConfig(bad, "x"), core::Error);
  bad = cfg;
  bad.motion.channels = {8};
  EXPECT_THROW(io::validateModelConfig(bad, "x"), core::Error);

  const auto dir = std::filesystem::temp_directory_path() / "ogm_test_motion_net";
  std::filesystem::create_directories(dir);
  Model m(ModelType::kOursMotion, cfg, 12);
  const model::Batch b = batch(2, 32, 4);
  for (int i = 0; i < 3; ++i) m.trainStep(b, Stage::kNextFrame);
  model::CheckpointMeta meta;
  meta.grid.rows = meta.grid.cols = 32;
  meta.grid.resolution = 0.33;
  model::saveModel(dir / "m.h5", m, meta);
  auto lm = model::loadModel(dir / "m.h5", ModelType::kOursMotion);
  EXPECT_EQ(lm.model.predict(b).eogm, m.predict(b).eogm);
  EXPECT_EQ(lm.model.config().train.grad_clip, 0.5);
  std::filesystem::remove_all(dir);
}
