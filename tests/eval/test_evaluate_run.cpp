// evaluateRun over a small dataset written through io: prediction files and baselines,
// and the bad inputs of the issue (shape / grid mismatch, unknown baseline, unwritable out).
#include <gtest/gtest.h>

#include <filesystem>

#include "core/error.hpp"
#include "eval/baselines.hpp"
#include "eval/evaluate_run.hpp"
#include "io/dataset.hpp"
#include "io/predictions.hpp"

namespace fs = std::filesystem;

namespace {
constexpr int kN = 32, kM = 3;
ogm::core::GridSpec grid(int n = kN) {
  ogm::core::GridSpec g;
  g.rows = g.cols = n;
  g.resolution = 0.5;
  return g;
}

// 4 test samples: a car box moving +1 column per frame along row 10..12, walls elsewhere.
ogm::io::SampleBatch batch(int count) {
  ogm::io::SampleBatch b;
  b.count = static_cast<std::size_t>(count);
  b.frames = 20;
  b.rows = b.cols = kN;
  b.max_agents = kM;
  const std::size_t cells = kN * kN;
  b.eogm.assign(b.count * 20 * 2 * cells, 0.f);
  b.smgm.assign(b.count * 20 * cells, 0);
  b.dynamic_mask.assign(b.count * 20 * cells, 0);
  b.ego_pose.assign(b.count * 20 * 3, 0.0);
  b.agents.assign(b.count * 20 * kM * 8, 0.f);
  b.agents_valid.assign(b.count * 20 * kM, 0);
  b.scenario.assign(b.count, "synthetic");
  b.run_seed.assign(b.count, 1);
  b.start_step.assign(b.count, 0);
  const auto g = grid();
  for (std::size_t s = 0; s < b.count; ++s)
    for (int t = 0; t < 20; ++t) {
      float* occ = b.eogm.data() + (s * 20 + t) * 2 * cells;
      float* fre = occ + cells;
      const int c0 = 2 + t + static_cast<int>(s);
      for (int r = 0; r < kN; ++r)
        for (int c = 0; c < kN; ++c) {
          const std::size_t i = static_cast<std::size_t>(r) * kN + c;
          const bool car = r >= 10 && r < 13 && c >= c0 && c < c0 + 6;
          if (car || r == 4) {
            occ[i] = 0.95f;
          } else if (r > 4) {
            fre[i] = 0.9f;
          }
          if (car) b.dynamic_mask[(s * 20 + t) * cells + i] = 1;
        }
      // the agent row matching the box: centre of columns c0..c0+5, rows 10..12
      float* a = b.agents.data() + ((s * 20 + t) * kM) * 8;
      const auto ctr = g.cellCentre(11, c0);
      a[0] = 2;
      a[1] = 0;
      a[2] = static_cast<float>(ctr.x() + 1.25);
      a[3] = static_cast<float>(ctr.y());
      a[5] = 2.6f;
      a[6] = 1.1f;
      a[7] = 5.f;
      b.agents_valid[(s * 20 + t) * kM] = 1;
    }
  return b;
}

struct Fixture {
  fs::path dir = fs::path(OGM_BINARY_DIR) / "test-evaluate-run";
  fs::path data = dir / "data.h5";
  Fixture() {
    fs::remove_all(dir);
    fs::create_directories(dir);
    ogm::io::DatasetAttributes a;
    a.grid = grid();
    a.max_agents = kM;
    ogm::io::DatasetWriter w(data, a);
    w.append(ogm::io::Split::kTest, batch(4));
    w.append(ogm::io::Split::kTrain, batch(1));
    w.close();
  }
  ~Fixture() { fs::remove_all(dir); }
  // a prediction file holding the persistence baseline's predictions
  fs::path persistenceFile(const std::string& name, const ogm::core::GridSpec& g, int count) {
    ogm::io::PredictionInfo info;
    info.split = "test";
    info.grid = g;
    info.model_type = "persistence";
    const fs::path f = dir / (name + ".h5");
    ogm::io::PredictionWriter w(f, info);
    const auto b = batch(count);
    const std::size_t frame = 2 * kN * kN;
    for (int s = 0; s < count; ++s) {
      std::vector<float> p = ogm::eval::persistenceBaseline(b.eogm.data() + s * 20 * frame, 5, kN, kN, 15);
      if (g != grid()) p.assign(15 * 2 * g.cellCount(), 0.f);
      w.append(p.data(), nullptr, 3.0f);
    }
    w.commit();
    return f;
  }
};
}  // namespace

TEST(EvaluateRun, ScoresFilesAndBaselinesAndWritesTheReport) {
  Fixture fx;
  ogm::eval::EvaluateOptions o;
  o.data = fx.data;
  o.out = fx.dir / "report";
  o.predictions.push_back({fx.persistenceFile("mine", grid(), 4), "", "pred", "", -1});
  o.config.report.qualitative_cases = 1;
  std::size_t last = 0;
  o.progress = [&](std::size_t done, std::size_t) { last = done; };
  const auto r = ogm::eval::evaluateRun(o);
  EXPECT_EQ(r.samples, 4u);
  EXPECT_EQ(last, 4u);
  ASSERT_EQ(r.models.size(), 3u);
  EXPECT_EQ(r.models[0].name, "mine");
  EXPECT_EQ(r.models[1].name, "persistence");
  EXPECT_EQ(r.models[2].name, "constant_velocity");
  EXPECT_DOUBLE_EQ(r.models[0].latency_ms, 3.0);
  // the file holds the persistence baseline's predictions: identical scores
  EXPECT_DOUBLE_EQ(r.models[0].metrics.mse.overall.mean, r.models[1].metrics.mse.overall.mean);
  EXPECT_DOUBLE_EQ(r.models[0].metrics.is.overall.mean, r.models[1].metrics.is.overall.mean);
  EXPECT_GT(r.models[1].metrics.mse.overall.mean, 0.0);
  // the moving car is seen at every step; persistence loses it once it has moved away
  const auto& pc = r.models[1].metrics.persistence[0];
  EXPECT_EQ(pc[0].seen, 4u);
  EXPECT_EQ(pc[0].held, 4u);
  EXPECT_EQ(pc[14].held, 0u);
  // constant velocity follows the car better than persistence on the dynamic cells
  EXPECT_LT(r.models[2].metrics.dynamic_mse.overall.mean, r.models[1].metrics.dynamic_mse.overall.mean);
  for (const char* f : {"metrics.json", "table.md", "per_step.csv", "index.html", "mse.png"})
    EXPECT_TRUE(fs::exists(o.out / f)) << f;
  EXPECT_EQ(std::distance(fs::directory_iterator(o.out), fs::directory_iterator()) > 8, true);
}

TEST(EvaluateRun, BadInputIsOneClearError) {
  Fixture fx;
  ogm::eval::EvaluateOptions o;
  o.data = fx.data;
  o.out = fx.dir / "report";
  auto expectError = [&](const ogm::eval::EvaluateOptions& opt, const std::string& needle) {
    try {
      ogm::eval::evaluateRun(opt);
      ADD_FAILURE() << "no error for " << needle;
    } catch (const ogm::core::Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(opt.out));
  };
  auto bad = o;
  bad.predictions.push_back({fx.persistenceFile("small", grid(16), 4), "", "pred", "", -1});
  expectError(bad, "16x16@0.5");
  bad = o;
  bad.predictions.push_back({fx.persistenceFile("short", grid(), 3), "", "pred", "", -1});
  expectError(bad, "3 predictions");
  bad = o;
  bad.baselines = {"oracle"};
  expectError(bad, "unknown baseline 'oracle'");
  bad = o;
  bad.baselines.clear();
  expectError(bad, "nothing to score");
  bad = o;
  bad.split = "val";
  expectError(bad, "empty");
  bad = o;
  bad.out = "/proc/nope/report";
  expectError(bad, "/proc/nope");
}
