// End to end: `ogmsim evaluate --model` on the tiny.yaml checkpoints of the `tiny_model`
// CTest fixture (tests/model), and a checkpoint that does not match the data.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/config/sensor.hpp"
#include "eval/image.hpp"
#include "eval/render.hpp"
#include "io/grids_h5.hpp"
#include "io/kitti.hpp"
#include "tests/eval/eval_fixture.hpp"
#include "tests/support/shell.hpp"

using namespace ogm_test;  // NOLINT: test fixture helpers

namespace {
using Result = ogm_test::ShellResult;
Result run(const std::string& args, const std::string& env = "") { return ogm_test::runOgmsim(args, env); }
int lines(const std::string& s) { return ogm_test::countLines(s); }
}  // namespace

// The `tiny_model` fixture (tests/model): tiny.yaml checkpoints trained once per ctest run.
TEST(EvaluateCli, TinyModelsEndToEnd) {
  const fs::path dir = OGM_TINY_MODEL_DIR;
  if (!fs::exists(dir / "prednet.h5")) GTEST_SKIP() << "run through ctest: needs the tiny_model fixture in " << dir;
  const auto out = fs::path(OGM_BINARY_DIR) / "test-evaluate-tiny";
  fs::remove_all(out);
  auto r = run("--quiet evaluate --data " + (dir / "data.h5").string() + " --model " + (dir / "ours.h5").string() +
               " --model " + (dir / "prednet.h5").string() + " --model " + (dir / "double-prong.h5").string() +
               " --model " + (dir / "ours-motion.h5").string() + " --threads 1 --qualitative 1 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream f(out / "metrics.json");
  const auto j = nlohmann::json::parse(f);
  for (const char* m : {"ours", "prednet", "double-prong", "ours-motion", "persistence", "constant_velocity",
                        "ego_motion_persistence", "oracle_motion"}) {
    ASSERT_TRUE(j["models"].contains(m)) << m;
    EXPECT_EQ(j["models"][m]["is"]["per_step"].size(), 15u) << m;
  }
  EXPECT_EQ(j["models"]["ours"]["kind"], "model");
  EXPECT_EQ(j["models"]["oracle_motion"]["kind"], "oracle");
  EXPECT_FALSE(j["models"]["ours-motion"].contains("semantic_forecast"));
  EXPECT_GT(j["models"]["ours"]["latency_ms"].get<double>(), 0.0);
  // ours forecasts SMGMs too: its semantic module is scored against semantic persistence
  const auto& sf = j["models"]["ours"]["semantic_forecast"];
  EXPECT_EQ(sf["variant"], "full");
  EXPECT_EQ(sf["model"]["accuracy"].size(), 15u);
  EXPECT_EQ(sf["persistence"]["miou"].size(), 15u);
  EXPECT_GE(sf["model"]["accuracy_all"].get<double>(), 0.0);
  EXPECT_FALSE(j["models"]["prednet"].contains("semantic_forecast"));
  int figures = 0;
  for (const auto& e : fs::directory_iterator(out))
    figures += e.path().filename().string().rfind("qualitative_", 0) == 0;
  EXPECT_EQ(figures, 1);
  EXPECT_TRUE(fs::exists(out / "index.html"));
  // no temporary prediction files left beside the report
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("test-evaluate-tiny.predictions"), std::string::npos) << e.path();
  // --max-samples: only the scored samples are predicted
  const auto one = fs::path(OGM_BINARY_DIR) / "test-evaluate-tiny-one";
  r = run("--quiet evaluate --data " + (dir / "data.h5").string() + " --model " + (dir / "prednet.h5").string() +
          " --max-samples 1 --baselines none --threads 1 --qualitative 0 --out " + one.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream f1(one / "metrics.json");
  EXPECT_EQ(nlohmann::json::parse(f1)["models"]["prednet"]["samples"], 1);
  fs::remove_all(one);
  // a qualitative sample outside the scored ones: refused before any inference (no
  // prediction folder made), one line, exit 2
  r = run("evaluate --data " + (dir / "data.h5").string() + " --model " + (dir / "prednet.h5").string() +
          " --max-samples 1 --qualitative-samples 5 --threads 1 --out " + one.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("qualitative sample 5 is out of range"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1 samples scored"), std::string::npos) << r.out;
  for (const auto& e : fs::directory_iterator(one.parent_path()))
    EXPECT_EQ(e.path().filename().string().find("test-evaluate-tiny-one.predictions"), std::string::npos) << e.path();
  EXPECT_FALSE(fs::exists(one));
  // a checkpoint that does not match the data (0.33 m grid vs 0.5 m): one line, exit 2
  Fixture fx("test-evaluate-tiny-mismatch");
  r = run("evaluate --data " + fx.data.string() + " --model " + (dir / "prednet.h5").string() + " --out " +
          (fx.dir / "r").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("grid"), std::string::npos) << r.out;
  fs::remove_all(out);
}

// --semantic-inputs: ours is scored once per semantic input, other models once.
TEST(EvaluateCli, SemanticInputsScoreOursWithItsSemanticForecastReplaced) {
  const fs::path dir = OGM_TINY_MODEL_DIR;
  if (!fs::exists(dir / "ours.h5")) GTEST_SKIP() << "run through ctest: needs the tiny_model fixture in " << dir;
  const auto out = fs::path(OGM_BINARY_DIR) / "test-evaluate-semantic-inputs";
  fs::remove_all(out);
  const std::string data = " --data " + (dir / "data.h5").string();
  const std::string models = " --model " + (dir / "ours.h5").string() + " --model " + (dir / "prednet.h5").string();
  auto r = run("--quiet evaluate" + data + models +
               " --semantic-inputs model,persistence,oracle --max-samples 2 --baselines none --threads 1"
               " --qualitative 0 --out " +
               out.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream f(out / "metrics.json");
  const auto j = nlohmann::json::parse(f);
  for (const char* m : {"ours", "ours-persistence-semantics", "ours-oracle-semantics", "prednet"})
    ASSERT_TRUE(j["models"].contains(m)) << m;
  EXPECT_EQ(j["models"].size(), 4u);  // no prednet-*-semantics rows
  // the oracle's semantic "forecast" is the truth: every observed cell right at every step
  for (const auto& a : j["models"]["ours-oracle-semantics"]["semantic_forecast"]["model"]["accuracy"])
    EXPECT_DOUBLE_EQ(a.get<double>(), 1.0);
  EXPECT_NE(j["models"]["ours"]["mse"]["mean"], j["models"]["ours-oracle-semantics"]["mse"]["mean"]);
  fs::remove_all(out);
  // bad input: one line, exit 2, naming the value
  r = run("evaluate" + data + models + " --semantic-inputs truth --out " + out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_EQ(lines(r.out), 1) << r.out;
  EXPECT_NE(r.out.find("'truth'"), std::string::npos) << r.out;
  r = run("evaluate" + data + " --model " + (dir / "prednet.h5").string() + " --semantic-inputs oracle --out " +
          out.string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("no --model is an 'ours' checkpoint"), std::string::npos) << r.out;
  r = run("predict" + data + " --model " + (dir / "prednet.h5").string() + " --semantic-input oracle --out " +
          (fs::path(OGM_BINARY_DIR) / "test-predict-oracle.h5").string());
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("applies to 'ours' checkpoints only"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(fs::path(OGM_BINARY_DIR) / "test-predict-oracle.h5"));
}
