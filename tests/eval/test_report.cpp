// Report writing from in-memory results: every file, its content, and bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/error.hpp"
#include "eval/baselines.hpp"
#include "eval/image.hpp"
#include "eval/report.hpp"
#include "tests/support/shell.hpp"

namespace fs = std::filesystem;

namespace {
using ogm_test::slurp;

// Two samples of a 16 x 16 world with a moving block; persistence and constant velocity.
ogm::eval::ReportInput makeInput() {
  ogm::eval::ReportInput in;
  in.spec.rows = in.spec.cols = 16;
  in.spec.resolution = 0.5;
  in.data_file = "synthetic.h5";
  in.split = "test";
  in.provenance = {{"ogmsim", "test"}};
  const std::size_t cells = 256, frame = 2 * cells;
  std::vector<ogm::eval::MetricsAccumulator> acc(2, ogm::eval::MetricsAccumulator(in.spec, 15));
  for (int s = 0; s < 2; ++s) {
    std::vector<float> seq(20 * frame, 0.f);
    std::vector<std::uint8_t> mask(15 * cells, 0);
    for (int t = 0; t < 20; ++t)
      for (int r = 0; r < 16; ++r)
        for (int c = 0; c < 16; ++c) {
          const bool in_block = r >= 6 && r < 9 && c >= (t / 2 + s) % 16 && c < (t / 2 + s) % 16 + 3;
          seq[t * frame + r * 16 + c] = in_block ? 0.95f : 0.f;
          seq[t * frame + cells + r * 16 + c] = in_block ? 0.f : (r < 12 ? 0.9f : 0.f);
          if (t >= 5 && in_block) mask[(t - 5) * cells + r * 16 + c] = 1;
        }
    const std::vector<std::vector<float>> preds = {ogm::eval::persistenceBaseline(seq.data(), 5, 16, 16),
                                                   ogm::eval::constantVelocityBaseline(seq.data(), 5, 16, 16)};
    ogm::eval::QualitativeCase qc;
    qc.sample = s;
    qc.gt = seq;
    for (int m = 0; m < 2; ++m) {
      ogm::eval::SampleView v;
      v.gt_eogm = seq.data() + 5 * frame;
      v.pred_eogm = preds[m].data();
      v.dynamic_mask = mask.data();
      acc[m].add(v);
      qc.pred.push_back(preds[m]);
    }
    in.cases.push_back(qc);
  }
  const char* names[] = {"persistence", "constant_velocity"};
  for (int m = 0; m < 2; ++m) {
    ogm::eval::ModelResult r;
    r.name = names[m];
    r.kind = "baseline";
    r.metrics = acc[m].summary();
    r.latency_ms = 0.5;
    in.models.push_back(r);
  }
  return in;
}
}  // namespace

TEST(Report, WritesEveryFile) {
  const fs::path dir = fs::path(OGM_BINARY_DIR) / "test-report-out";
  fs::remove_all(dir);
  const auto in = makeInput();
  const auto out = ogm::eval::writeReport(in, dir);
  EXPECT_TRUE(out.warnings.empty()) << out.warnings.front();
  for (const char* f : {"metrics.json", "table.md", "per_step.csv", "mse.png", "is.png", "dynamic_mse.png",
                        "persistence.png", "qualitative_0.png", "qualitative_1.png", "animation_0.mp4", "index.html"})
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  const auto j = nlohmann::json::parse(slurp(dir / "metrics.json"));
  EXPECT_EQ(j["samples"], 2);
  EXPECT_EQ(j["model_order"][0], "persistence");
  const auto& p = j["models"]["persistence"];
  EXPECT_EQ(p["mse"]["per_step"].size(), 15u);
  EXPECT_EQ(p["is"]["per_step_stderr"].size(), 15u);
  EXPECT_TRUE(p["dynamic_mse"].contains("cellwise_stderr"));
  EXPECT_EQ(p["object_persistence"]["pedestrian"]["seen"].size(), 15u);
  EXPECT_DOUBLE_EQ(p["latency_ms"].get<double>(), 0.5);
  EXPECT_NEAR(p["mse"]["mean"].get<double>(), in.models[0].metrics.mse.overall.mean, 1e-12);
  for (std::size_t c = 0; c < 3; ++c)
    EXPECT_DOUBLE_EQ(p["is_missing_in_pred"][ogm::eval::kIsClassNames[c]].get<double>(),
                     in.models[0].metrics.is_missing_in_pred[c]);
  const auto& oc = p["occupied_cells"];
  const auto ot = in.models[0].metrics.occupiedTotal();
  EXPECT_EQ(oc["static"]["gt_cells"].get<std::size_t>(), ot.gt[0]);
  EXPECT_EQ(oc["dynamic"]["held"].get<std::size_t>(), ot.held[1]);
  EXPECT_EQ(oc["per_step"].size(), 15u);
  if (ot.gt[0]) {
    EXPECT_DOUBLE_EQ(oc["static"]["recall"].get<double>(), ot.recall(0));
  } else {
    EXPECT_TRUE(oc["static"]["recall"].is_null());
  }
  const std::string table = slurp(dir / "table.md");
  EXPECT_NE(table.find("| model | MSE ×10⁻² | IS | dynamic MSE ×10⁻³ |"), std::string::npos) << table;
  EXPECT_NE(table.find("| constant_velocity |"), std::string::npos);
  EXPECT_NE(table.find("## IS: predicted frames lacking a class the ground truth has"), std::string::npos);
  EXPECT_NE(table.find("| persistence | 0.0 / 0.0 / 0.0 |"), std::string::npos) << table;
  EXPECT_NE(table.find("| model | static recall | static mean m(O) | dynamic recall |"), std::string::npos);
  const std::string csv = slurp(dir / "per_step.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 15);
  EXPECT_NE(csv.find("persistence,15,1.50,"), std::string::npos);
  // the figure: 3 rows (gt + 2 models) x 9 columns of 32 px tiles
  const auto fig = ogm::eval::readPng(dir / "qualitative_0.png");
  EXPECT_EQ(fig.width, 150 + 4 + 9 * (32 + 4));
  EXPECT_EQ(fig.height, 24 + 4 + 3 * (32 + 4));
  // plots are drawn, not blank
  const auto plot = ogm::eval::readPng(dir / "mse.png");
  std::set<std::uint32_t> colours;
  for (std::size_t i = 0; i < plot.rgba.size(); i += 4)
    colours.insert(plot.rgba[i] << 16 | plot.rgba[i + 1] << 8 | plot.rgba[i + 2]);
  EXPECT_GT(colours.size(), 4u);
  const std::string html = slurp(dir / "index.html");
  for (const char* ref : {"mse.png", "qualitative_1.png", "animation_1.mp4", "metrics.json", "constant_velocity"})
    EXPECT_NE(html.find(ref), std::string::npos) << ref;
  // rewriting replaces the folder as a whole
  ogm::eval::writeReport(in, dir);
  EXPECT_TRUE(fs::exists(dir / "index.html"));
}

TEST(Report, BadInputIsAnError) {
  auto in = makeInput();
  in.cases[0].pred.pop_back();
  EXPECT_THROW(ogm::eval::writeReport(in, fs::path(OGM_BINARY_DIR) / "test-report-bad"), ogm::core::Error);
  EXPECT_FALSE(fs::exists(fs::path(OGM_BINARY_DIR) / "test-report-bad"));
  EXPECT_THROW(ogm::eval::writeReport(makeInput(), "/proc/forbidden/report"), ogm::core::Error);
}
