// evaluateRun over a small dataset written through io: prediction files and baselines,
// and the bad inputs of the issue (shape / grid mismatch, unknown baseline, unwritable out).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.hpp"
#include "eval/baselines.hpp"
#include "eval/evaluate_run.hpp"
#include "io/dataset.hpp"
#include "io/predictions.hpp"
#include "tests/eval/eval_fixture.hpp"

namespace fs = std::filesystem;

using namespace ogm_test;  // NOLINT: test fixture helpers

TEST(EvaluateRun, ScoresFilesAndBaselinesAndWritesTheReport) {
  Fixture fx("test-evaluate-run");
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
  ASSERT_EQ(r.models.size(), 5u);
  EXPECT_EQ(r.models[0].name, "mine");
  EXPECT_EQ(r.models[1].name, "persistence");
  EXPECT_EQ(r.models[2].name, "constant_velocity");
  EXPECT_EQ(r.models[3].name, "ego_motion_persistence");
  EXPECT_EQ(r.models[4].name, "oracle_motion");
  EXPECT_EQ(r.models[3].kind, "baseline");
  EXPECT_EQ(r.models[4].kind, "oracle");
  // the oracle moves the car with its true future box: it still holds it at the last step
  EXPECT_EQ(r.models[4].metrics.persistence[0][14].held, 4u);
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
  Fixture fx("test-evaluate-run-bad-input");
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
  bad = o;
  bad.config.report.qualitative_samples = {4};
  expectError(bad, "qualitative sample 4 is out of range");
}

TEST(EvaluateRun, NamedQualitativeSamplesAreShownBesideTheAutomaticPicks) {
  Fixture fx("test-evaluate-run-qualitative");
  ogm::eval::EvaluateOptions o;
  o.data = fx.data;
  o.out = fx.dir / "report";
  o.baselines = {"persistence"};
  o.config.report.qualitative_cases = 0;
  o.config.report.qualitative_samples = {3, 1, 3};
  ogm::eval::evaluateRun(o);
  EXPECT_TRUE(fs::exists(o.out / "qualitative_1.png"));
  EXPECT_TRUE(fs::exists(o.out / "qualitative_3.png"));
  EXPECT_FALSE(fs::exists(o.out / "qualitative_0.png"));
  EXPECT_FALSE(fs::exists(o.out / "qualitative_2.png"));
}

TEST(EvaluateRun, ScoresTheSemanticForecastOfFilesThatHaveOne) {
  Fixture fx("test-evaluate-run-semantic");
  // a file whose SMGM forecast is the ground truth itself (one-hot), eOGMs persistence
  ogm::io::PredictionInfo info;
  info.split = "test";
  info.grid = grid();
  info.model_type = "ours";
  info.num_classes = 12;
  const fs::path f = fx.dir / "oracle.h5";
  {
    ogm::io::PredictionWriter w(f, info);
    const auto b = batch(4);
    const std::size_t cells = kN * kN, frame = 2 * cells;
    for (int s = 0; s < 4; ++s) {
      const auto p = ogm::eval::persistenceBaseline(b.eogm.data() + s * 20 * frame, 5, kN, kN, 15);
      std::vector<float> sm(15 * 12 * cells, 0.f);
      for (int k = 0; k < 15; ++k)
        for (std::size_t i = 0; i < cells; ++i)
          sm[(static_cast<std::size_t>(k) * 12 + b.smgm[(s * 20 + 5 + k) * cells + i]) * cells + i] = 1.f;
      w.append(p.data(), sm.data(), 1.f);
    }
    w.commit();
  }
  ogm::eval::EvaluateOptions o;
  o.data = fx.data;
  o.out = fx.dir / "report";
  o.predictions.push_back({f, "oracle", "pred", "", -1});
  o.baselines = {"persistence"};
  const auto r = ogm::eval::evaluateRun(o);
  ASSERT_TRUE(r.models[0].semantic.has_value());
  EXPECT_FALSE(r.models[1].semantic.has_value());  // the eOGM baseline forecasts no semantics
  const auto& s = *r.models[0].semantic;
  EXPECT_EQ(s.samples, 4u);
  EXPECT_DOUBLE_EQ(s.model.accuracy_all, 1.0);
  EXPECT_DOUBLE_EQ(s.model.miou_all, 1.0);
  // semantic persistence at step 0: the car (3 x 6 cells) has moved one column, so 3 of
  // its cells are road and 3 road cells car, of the 28 x 32 observed cells
  EXPECT_DOUBLE_EQ(s.persistence.accuracy[0], (896.0 - 6.0) / 896.0);
  EXPECT_DOUBLE_EQ(s.persistence.iou[1][0], 15.0 / 21.0);
  EXPECT_DOUBLE_EQ(s.persistence.iou[8][0], 843.0 / 849.0);
  EXPECT_DOUBLE_EQ(s.persistence.iou[1][14], 0.0);  // 15 columns on: no overlap left
  EXPECT_DOUBLE_EQ(s.persistence.miou[0], (1.0 + 15.0 / 21.0 + 843.0 / 849.0) / 3.0);
  // the one-hot oracle never says "unobserved" where the ground truth observes: the same
  // scores over the observed classes; the latest observation equals the last frame's here
  ASSERT_TRUE(s.has_observed_only);
  EXPECT_DOUBLE_EQ(s.model_observed.accuracy_all, 1.0);
  EXPECT_DOUBLE_EQ(s.persistence_latest.accuracy[0], s.persistence.accuracy[0]);
  const std::string md = [&] {
    std::ifstream in(o.out / "table.md");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  EXPECT_NE(md.find("Semantic forecast"), std::string::npos);
  EXPECT_NE(md.find("| oracle | full | semantic module | 100.0 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| oracle | full | semantic module, observed classes only | 100.0 |"), std::string::npos) << md;
  std::ifstream mj(o.out / "metrics.json");
  const auto j = nlohmann::json::parse(mj);
  EXPECT_DOUBLE_EQ(j["models"]["oracle"]["semantic_forecast"]["persistence"]["iou"]["car"][0].get<double>(),
                   15.0 / 21.0);
  EXPECT_DOUBLE_EQ(j["models"]["oracle"]["semantic_forecast"]["model_observed"]["accuracy_all"].get<double>(), 1.0);
  EXPECT_TRUE(j["models"]["oracle"]["semantic_forecast"].contains("persistence_latest"));
  EXPECT_FALSE(j["models"]["persistence"].contains("semantic_forecast"));
}
