#include <gtest/gtest.h>

#include "core/error.hpp"
#include "io/predictions.hpp"

using namespace ogm;
namespace fs = std::filesystem;

TEST(Predictions, StreamsSamplesAndAttributes) {
  const fs::path f = fs::temp_directory_path() / "ogm_test_pred.h5";
  fs::remove(f);
  io::PredictionInfo info;
  info.source_data_hash = "abc";
  info.split = "test";
  info.checkpoint_hash = "def";
  info.model_type = "ours";
  info.num_classes = 3;
  info.predicted_frames = 2;
  info.grid = core::GridSpec{4, 4, 0.5};
  {
    io::PredictionWriter w(f, info);
    for (int i = 0; i < 3; ++i) {
      std::vector<float> e(2 * 2 * 16, static_cast<float>(i)), s(2 * 3 * 16, 0.5f);
      w.append(e.data(), s.data(), 10.0f + static_cast<float>(i));
    }
    EXPECT_FALSE(fs::exists(f));  // nothing at the target before commit
    w.commit();
  }
  io::PredictionReader r(f);
  EXPECT_EQ(r.size(), 3u);
  EXPECT_EQ(r.info().split, "test");
  EXPECT_EQ(r.info().source_data_hash, "abc");
  EXPECT_EQ(r.info().checkpoint_hash, "def");
  EXPECT_EQ(r.info().grid, info.grid);
  EXPECT_EQ(r.eogm(2), std::vector<float>(64, 2.0f));
  EXPECT_EQ(r.smgm(1).size(), 96u);
  EXPECT_EQ(r.latencyMs(), (std::vector<float>{10, 11, 12}));
  EXPECT_THROW(r.eogm(3), core::Error);
  fs::remove(f);
}

TEST(Predictions, AbandonedWriterLeavesNothing) {
  const fs::path f = fs::temp_directory_path() / "ogm_test_pred_abandoned.h5";
  fs::remove(f);
  {
    io::PredictionInfo info;
    info.grid = core::GridSpec{4, 4, 0.5};
    io::PredictionWriter w(f, info);
    std::vector<float> e(15 * 2 * 16, 0.1f);
    w.append(e.data(), nullptr, 1.0f);
    EXPECT_THROW(w.append(e.data(), e.data(), 1.0f), core::Error);  // no classes in this file
  }
  EXPECT_FALSE(fs::exists(f));
}
